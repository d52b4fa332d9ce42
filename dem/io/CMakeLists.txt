# sandbridge_dem_io: particle snapshots (HDF5 + XDMF) for ParaView and checkpoint files. Uses the
# OpenMPI build of HDF5 that deal.II links, so that one process never holds two HDF5 libraries
# (docs/architecture.md).
add_library(sandbridge_dem_io
  particle_snapshot.cc
  checkpoint_file.cc
  hdf5_file_image.cc
  particle_fields.cc
)
target_include_directories(sandbridge_dem_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sandbridge_dem_io
  PUBLIC sandbridge_dem
  PRIVATE PkgConfig::HDF5_MPI MPI::MPI_C sandbridge_warnings)

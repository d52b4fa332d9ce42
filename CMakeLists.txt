cmake_minimum_required(VERSION 3.21)
project(sandbridge VERSION 0.1.0 LANGUAGES C CXX)

# sandbridge: hybrid DEM / FEM simulator of sand production around wells.
# Module arrows (one way): apps -> bridge -> {dem, fem}. dem/ never sees deal.II,
# fem/ never sees dem/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SANDBRIDGE_WERROR "Treat warnings as errors (CI)" OFF)
option(SANDBRIDGE_ASSERTS "Keep sandbridge assertions in optimised builds" OFF)
option(SANDBRIDGE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SANDBRIDGE_TSAN "Build with ThreadSanitizer (clang and LLVM's libomp only)" OFF)

# ---- Dependencies -------------------------------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# One HDF5 in every process: the OpenMPI build that deal.II links (docs/architecture.md).
pkg_check_modules(HDF5_MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
find_package(Python3 COMPONENTS Interpreter)

# deal.II as an interface target. Its include directories are marked SYSTEM so that its headers do
# not trip our warnings; /usr/include is dropped from that list because -isystem /usr/include
# breaks libstdc++'s #include_next.
set(_dealii_includes ${DEAL_II_INCLUDE_DIRS})
list(REMOVE_ITEM _dealii_includes /usr/include)
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})  # the imported deal.II targets and their dependencies
endif()
add_library(sandbridge_dealii INTERFACE)
target_include_directories(sandbridge_dealii SYSTEM INTERFACE ${_dealii_includes})
target_compile_definitions(sandbridge_dealii INTERFACE ${DEAL_II_USER_DEFINITIONS})
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_link_libraries(sandbridge_dealii INTERFACE ${DEAL_II_TARGET_DEBUG})
  target_compile_definitions(sandbridge_dealii INTERFACE ${DEAL_II_USER_DEFINITIONS_DEBUG})
else()
  target_link_libraries(sandbridge_dealii INTERFACE ${DEAL_II_TARGET_RELEASE})
endif()

# ---- Project-wide flags -------------------------------------------------------------------------
add_library(sandbridge_warnings INTERFACE)
target_compile_options(sandbridge_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                     -Wnon-virtual-dtor -Woverloaded-virtual)
if(SANDBRIDGE_WERROR)
  target_compile_options(sandbridge_warnings INTERFACE -Werror)
endif()
if(SANDBRIDGE_ASSERTS)
  add_compile_definitions(SANDBRIDGE_ASSERTS=1)
endif()
if(SANDBRIDGE_SANITIZE AND SANDBRIDGE_TSAN)
  message(FATAL_ERROR "SANDBRIDGE_SANITIZE (ASan) and SANDBRIDGE_TSAN cannot share one build")
endif()
if(SANDBRIDGE_SANITIZE)
  # -fno-sanitize-recover: a UBSan finding aborts the test instead of printing and going on, so
  # that ctest sees it as a failure (ASan always aborts).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(SANDBRIDGE_TSAN)
  # GCC's libgomp is not instrumented for ThreadSanitizer: its barriers and reductions look like
  # races. LLVM's libomp with its Archer tool (libarcher.so, loaded through OMP_TOOL_LIBRARIES)
  # tells TSan about the OpenMP synchronisation, so TSan needs clang and its libomp.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SANDBRIDGE_TSAN needs clang (LLVM's libomp); see the tsan preset")
  endif()
  # -Wno-pass-failed: TSan's instrumentation keeps the `omp simd` loops scalar, and clang says so.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-pass-failed)
  add_link_options(-fsanitize=thread)
endif()
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_compile_options(-O3)
endif()

# ---- Modules --------------------------------------------------------------------------------------
add_subdirectory(dem)
add_subdirectory(dem/spf)
add_subdirectory(dem/io)
add_subdirectory(dem/sdp)
add_subdirectory(fem)
add_subdirectory(bridge)
add_subdirectory(apps)

enable_testing()
add_subdirectory(tests)

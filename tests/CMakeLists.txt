# Unit and verification tests. Each module's tests link only what they test.
include(GoogleTest)
add_subdirectory(dem)
add_subdirectory(spf)
add_subdirectory(dem_io)
add_subdirectory(sdp)
add_subdirectory(fem)
add_subdirectory(bridge)
add_subdirectory(apps)

# Header-only: units, rotations, Earth frames and constants, and eq. (9). Every library links it
# instead of writing its own copy.
add_library(coopnav_core INTERFACE)
add_library(coopnav::core ALIAS coopnav_core)
target_include_directories(coopnav_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_core INTERFACE Eigen3::Eigen)

add_subdirectory(tests)

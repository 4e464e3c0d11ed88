coopnav_library(NAME estimator
  SOURCES
    src/earth.cpp
    src/imu_grade.cpp
    src/geodesy.cpp
    src/nav_state.cpp
    src/mechanization.cpp
    src/error_dynamics.cpp
    src/chi_square.cpp
    src/update_outcome.cpp
    src/filter_config.cpp
    src/pseudorange_model.cpp
    src/magnetometer_model.cpp
    src/cooperative_model.cpp
    src/position_velocity_model.cpp
    src/zero_velocity_model.cpp
    src/non_holonomic_model.cpp
    src/alignment.cpp
    src/cooperative_filter.cpp
  PUBLIC_LIBS coopnav::core Eigen3::Eigen
  PRIVATE_LIBS coopnav::geographiclib)

add_subdirectory(tests)

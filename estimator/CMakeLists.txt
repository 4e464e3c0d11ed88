coopnav_library(NAME estimator
  SOURCES
    src/earth.cpp
    src/imu_grade.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS coopnav::geographiclib)

add_subdirectory(tests)

coopnav_test(NAME estimator_unit_tests LABEL unit
  SOURCES earth_test.cpp imu_grade_test.cpp mechanization_test.cpp filter_test.cpp jacobian_test.cpp
    correlated_errors_test.cpp covariance_kernels_test.cpp heading_fit_test.cpp alignment_test.cpp
  LIBS coopnav::estimator)
# The covariance kernels are internal headers of the library.
target_include_directories(estimator_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)

coopnav_test(NAME estimator_realdata_tests LABEL realdata
  SOURCES realdata_drive_test.cpp
  LIBS coopnav::estimator)

coopnav_test(NAME estimator_allocation_tests LABEL unit
  SOURCES allocation_test.cpp
  LIBS coopnav::estimator)

coopnav_test(NAME estimator_realdata_walk_tests LABEL realdata
  SOURCES realdata_walk_test.cpp
  LIBS coopnav::estimator coopnav::gnss)

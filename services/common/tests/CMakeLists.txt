coopnav_test(NAME service_common_tests LABEL unit
  SOURCES log_test.cpp
  LIBS coopnav::service_common)
coopnav_test(NAME trajectory_unit_tests LABEL unit
  SOURCES trajectory_test.cpp
  LIBS coopnav::trajectory coopnav::gnss coopnav::msgs)

coopnav_test(NAME service_common_tests LABEL unit
  SOURCES log_test.cpp
  LIBS coopnav::service_common)

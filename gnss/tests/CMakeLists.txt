coopnav_test(NAME gnss_unit_tests LABEL unit
  SOURCES time_test.cpp
  LIBS coopnav::gnss)
coopnav_test(NAME gnss_realdata_tests LABEL realdata
  SOURCES navigation_data_test.cpp spp_test.cpp
  LIBS coopnav::gnss)

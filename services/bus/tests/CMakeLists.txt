coopnav_test(NAME bus_unit_tests LABEL unit
  SOURCES vendor_test.cpp
  LIBS coopnav::bus)
coopnav_test(NAME bus_integration_tests LABEL integration
  SOURCES participant_test.cpp
  LIBS coopnav::bus)

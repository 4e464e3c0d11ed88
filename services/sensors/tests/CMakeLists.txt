coopnav_test(NAME sensors_service_tests LABEL service TIMEOUT 60
  SOURCES sensors_service_test.cpp
  LIBS coopnav::sensors_service coopnav::bus)

coopnav_test(NAME core_unit_tests LABEL unit
  SOURCES units_test.cpp rotation_test.cpp earth_test.cpp frames_test.cpp line_of_sight_test.cpp
  LIBS coopnav::core coopnav::geographiclib)

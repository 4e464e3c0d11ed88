coopnav_test(NAME vision_unit_tests LABEL unit
  SOURCES pinhole_test.cpp
  LIBS coopnav::vision)

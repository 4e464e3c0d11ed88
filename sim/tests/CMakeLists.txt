coopnav_test(NAME sim_unit_tests LABEL unit
  SOURCES formation_test.cpp
  LIBS coopnav::sim)

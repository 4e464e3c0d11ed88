# Cross-cutting tests: third-party wiring here; multi-process and multi-host
# tests join them as the services arrive. Library unit tests sit next to each library.
coopnav_test(NAME wiring_tests LABEL unit
  SOURCES wiring/wiring_test.cpp
  LIBS Eigen3::Eigen coopnav::opencv coopnav::geographiclib coopnav::msgs)

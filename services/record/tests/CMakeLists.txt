# The MCAP writer and reader on files (ctest -R mcap).
coopnav_test(NAME mcap_unit_tests LABEL unit TIMEOUT 120
  SOURCES mcap_test.cpp
  LIBS coopnav::record)
# The recorder and the player on the in-process bus with a step clock.
coopnav_test(NAME mcap_service_tests LABEL service TIMEOUT 60
  SOURCES recorder_test.cpp
  LIBS coopnav::record coopnav::bus coopnav::msgs coopnav_bus_test_support)
# Our files through the reference reader, @mcap/core from npm (tests/js).
coopnav_test(NAME mcap_integration_tests LABEL integration TIMEOUT 180
  SOURCES reference_reader_test.cpp
  LIBS coopnav::record coopnav::bus coopnav::msgs coopnav_bus_test_support)
target_compile_definitions(mcap_integration_tests PRIVATE COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

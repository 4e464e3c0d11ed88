# Test support of the bus: deterministic full messages and a typed topic dispatch.
add_library(coopnav_bus_test_support STATIC support/sample_messages.cpp)
target_include_directories(coopnav_bus_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(coopnav_bus_test_support PRIVATE ${COOPNAV_WARNINGS})
target_link_libraries(coopnav_bus_test_support PUBLIC coopnav::bus coopnav::msgs)

# bus_probe: the helper process of the multi-process tests and benchmarks.
add_executable(bus_probe bus_probe.cpp)
set_target_properties(bus_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_compile_options(bus_probe PRIVATE ${COOPNAV_WARNINGS})
target_link_libraries(bus_probe PRIVATE coopnav_bus_test_support)

coopnav_test(NAME bus_unit_tests LABEL unit
  SOURCES vendor_test.cpp topics_test.cpp inproc_test.cpp
  LIBS coopnav::bus coopnav_bus_test_support)
coopnav_test(NAME bus_integration_tests LABEL integration
  SOURCES participant_test.cpp roundtrip_test.cpp robustness_test.cpp
  LIBS coopnav::bus coopnav_bus_test_support)
target_include_directories(bus_integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
coopnav_test(NAME bus_multiprocess_tests LABEL multiprocess
  SOURCES multiprocess_test.cpp
  LIBS coopnav::bus coopnav_bus_test_support)
target_compile_definitions(bus_multiprocess_tests PRIVATE COOPNAV_BUS_PROBE="$<TARGET_FILE:bus_probe>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bus_multiprocess_tests bus_probe)

# The monitor service on simulated time: its core's checks and liveness rules, its JSON, and the
# bus adapter on the in-process bus with a step clock (no processes, no DDS).
coopnav_test(NAME monitor_service_tests LABEL service TIMEOUT 60
  SOURCES core_test.cpp node_test.cpp station_test.cpp
  LIBS coopnav::monitor_service coopnav::core coopnav::bus coopnav::msgs nlohmann_json::nlohmann_json)
target_include_directories(monitor_service_tests PRIVATE ${PROJECT_SOURCE_DIR}/services/bus/src)

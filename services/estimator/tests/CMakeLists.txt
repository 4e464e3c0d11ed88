# The estimator service on simulated time: its core's state machine and input checks, and the bus
# adapter on the in-process bus with a step clock (no processes, no DDS).
coopnav_test(NAME estimator_service_tests LABEL service TIMEOUT 60
  SOURCES core_test.cpp node_test.cpp
  LIBS coopnav::estimator_service coopnav::bus)
target_include_directories(estimator_service_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/services/bus/src)

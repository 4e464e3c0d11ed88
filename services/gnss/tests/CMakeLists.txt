# The gnss service on simulated time: a vehicle's raw publisher and the chief's CDGNSS, cores and
# nodes on the in-process bus with a step clock, receivers' raw observables from
# gnss::ObservableSimulator (no processes).
coopnav_test(NAME gnss_service_tests LABEL service TIMEOUT 60
  SOURCES cdgnss_service_test.cpp raw_publisher_service_test.cpp
  LIBS coopnav::gnss_service coopnav::service_common coopnav::bus)
target_include_directories(gnss_service_tests PRIVATE ${PROJECT_SOURCE_DIR}/services/bus/src)

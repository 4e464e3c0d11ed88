coopnav_test(NAME gnss_unit_tests LABEL unit
  SOURCES time_test.cpp code_observables_test.cpp hostile_input_test.cpp
  LIBS coopnav::gnss coopnav::rtklib)
target_include_directories(gnss_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
coopnav_test(NAME gnss_realdata_tests LABEL realdata
  SOURCES navigation_data_test.cpp spp_test.cpp rtklib_round_trip_test.cpp cdgnss_rnx2rtkp_test.cpp
    cdgnss_engine_test.cpp receiver_test.cpp rtcm_round_trip_test.cpp spirent_rtk_test.cpp
    byte_stream_test.cpp observable_simulator_test.cpp
  LIBS coopnav::gnss coopnav::rtklib)
target_include_directories(gnss_realdata_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)

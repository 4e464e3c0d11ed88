# The vision service on the in-process bus and a step clock: real pixels (rendered), real OpenCV.
coopnav_test(NAME vision_service_tests LABEL service TIMEOUT 60
  SOURCES vision_service_test.cpp
  LIBS coopnav::vision_service coopnav::vision coopnav::bus coopnav::msgs)

# `coopnav vision` in flight: no scenario, a vehicle file, the calibration shipped in deploy/ and
# an image folder of rendered PNGs; and the error when a piece is missing.
add_executable(vision_service_make_frames make_frames.cpp)
set_target_properties(vision_service_make_frames PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_compile_options(vision_service_make_frames PRIVATE ${COOPNAV_WARNINGS})
target_link_libraries(vision_service_make_frames PRIVATE coopnav::vision)
set(_frames_dir ${CMAKE_CURRENT_BINARY_DIR}/flight_frames)
add_test(NAME vision_service_flight_frames
  COMMAND vision_service_make_frames ${PROJECT_SOURCE_DIR}/deploy/cameras/chief-cam0.yaml ${_frames_dir} 3)
set_tests_properties(vision_service_flight_frames PROPERTIES LABELS service TIMEOUT 30 FIXTURES_SETUP vision_flight_frames)
set(_vehicle ${PROJECT_SOURCE_DIR}/deploy/vehicles/chief-camera.yaml)
add_test(NAME vision_service_starts_without_scenario
  COMMAND coopnav vision --vehicle chief --vehicle-config ${_vehicle} --frames images:${_frames_dir} --fps 10
          --association-wait 0.2 --duration 3 --domain 151)
set_tests_properties(vision_service_starts_without_scenario PROPERTIES LABELS service TIMEOUT 30
  FIXTURES_REQUIRED vision_flight_frames
  PASS_REGULAR_EXPRESSION "vehicle file [^\n]*chief-camera.yaml, LOS from frames images:.*frames images:[^ ]* 3 read, 0 bad, source: end of stream")
add_test(NAME vision_service_without_scenario_needs_vehicle_file
  COMMAND coopnav vision --vehicle chief --frames images:${_frames_dir} --domain 151)
set_tests_properties(vision_service_without_scenario_needs_vehicle_file PROPERTIES LABELS service TIMEOUT 30
  PASS_REGULAR_EXPRESSION "vision: without --scenario, give --vehicle-config FILE")
add_test(NAME vision_service_without_calibration
  COMMAND coopnav vision --vehicle walker --vehicle-config ${PROJECT_SOURCE_DIR}/deploy/vehicles/ublox-icm-walk.yaml
          --frames images:${_frames_dir} --domain 151)
set_tests_properties(vision_service_without_calibration PROPERTIES LABELS service TIMEOUT 30
  PASS_REGULAR_EXPRESSION "vision: no camera calibration: give --calibration FILE or camera.calibration in")

add_executable(coopnav
  main.cpp
  spp_command.cpp
  cdgnss_command.cpp
  dds_check_command.cpp
  sim_command.cpp
  paper_command.cpp
  swarm.cpp
  sensors_command.cpp
  sensor_streams.cpp
  gnss_service_command.cpp
  gnss_setup.cpp
  gnss_sim_source.cpp
  receiver_source.cpp
  imu_log.cpp
  vision_command.cpp
  vision_setup.cpp
  estimator_command.cpp
  estimator_setup.cpp
  evaluate_command.cpp
  vehicle_config.cpp
  monitor_command.cpp
  monitor_setup.cpp
  launch_command.cpp
  record_command.cpp
  replay_command.cpp
  estimator_replay.cpp)
target_compile_options(coopnav PRIVATE ${COOPNAV_WARNINGS})
target_compile_definitions(coopnav PRIVATE COOPNAV_VERSION="${PROJECT_VERSION}")
target_link_libraries(coopnav PRIVATE coopnav::gnss coopnav::sim coopnav::sim_live coopnav::estimator coopnav::bus coopnav::service_common
  coopnav::estimator_service coopnav::evaluate_service coopnav::sensors_service coopnav::vision_service
  coopnav::gnss_service coopnav::monitor_service coopnav::service_json coopnav::launch coopnav::record coopnav::trajectory
  yaml-cpp CLI11::CLI11)

# The offline CDGNSS tool on RTKLIB's GEONET pair (when scripts/setup fetched it).
set(_geonet "${COOPNAV_RTKLIB_CACHE}/test/data/rinex")
if(EXISTS "${_geonet}/07590920.05o")
  add_test(NAME cli_cdgnss_geonet
    COMMAND coopnav cdgnss --base ${_geonet}/07590920.05o --rover ${_geonet}/30400920.05o
            --nav ${_geonet}/07590920.05n --out ${CMAKE_CURRENT_BINARY_DIR}/cdgnss_geonet.csv)
  set_tests_properties(cli_cdgnss_geonet PROPERTIES LABELS realdata TIMEOUT 60
    PASS_REGULAR_EXPRESSION "fix ratio 100.0 %.*length 33[0-9][0-9]\\.[0-9]+ m.*wrote 115 lines")
  add_test(NAME cli_cdgnss_usage_error COMMAND coopnav cdgnss --base /nonexistent --rover x --nav y)
  set_tests_properties(cli_cdgnss_usage_error PROPERTIES LABELS unit WILL_FAIL TRUE)
endif()

# The live swarm: every service its own process, deputies joining and leaving.
coopnav_test(NAME swarm_multiprocess_tests LABEL multiprocess TIMEOUT 180
  SOURCES tests/swarm_multiprocess_test.cpp
  LIBS coopnav::test_support coopnav::record)
target_compile_definitions(swarm_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(swarm_multiprocess_tests coopnav)

# The vision service: vision/los from detections in rendered frames, fused by the estimator.
coopnav_test(NAME vision_multiprocess_tests LABEL multiprocess TIMEOUT 120
  SOURCES tests/vision_multiprocess_test.cpp
  LIBS coopnav::test_support coopnav::opencv)
target_compile_definitions(vision_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(vision_multiprocess_tests coopnav)

# Configuration errors of the swarm services are reported with the reason.
set(_paper_scenario "${PROJECT_SOURCE_DIR}/sim/scenarios/paper/mu0_dchi70_r100.yaml")
add_test(NAME cli_swarm_bad_clock
  COMMAND coopnav estimator --vehicle chief --scenario ${_paper_scenario} --clock sim:abc)
set_tests_properties(cli_swarm_bad_clock PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "--clock: START 'abc' is not an integer")
add_test(NAME cli_swarm_bad_rate
  COMMAND coopnav sensors --vehicle chief --scenario ${_paper_scenario} --clock sim:scenario:0)
set_tests_properties(cli_swarm_bad_rate PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "RATE '0' must be a number in \\(0, 1000\\]")
add_test(NAME cli_swarm_unknown_vehicle
  COMMAND coopnav gnss --vehicle nobody --scenario ${_paper_scenario})
set_tests_properties(cli_swarm_unknown_vehicle PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "vehicle 'nobody' is not in scenario")
add_test(NAME cli_swarm_manifest_without_scenario
  COMMAND coopnav launch ${PROJECT_SOURCE_DIR}/deploy/dds/loopback/cyclonedds.xml)
set_tests_properties(cli_swarm_manifest_without_scenario PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "launch: .*cyclonedds.xml: ")
# The monitor starts from a domain alone; every line of --log-format json is a JSON object.
add_test(NAME cli_monitor_without_scenario COMMAND coopnav monitor --domain 231 --until 0.5 --log-format json)
set_tests_properties(cli_monitor_without_scenario PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "^{\"event\":\"summary\",\"vehicles\":0,")
add_test(NAME cli_monitor_scenario_clock_without_scenario COMMAND coopnav monitor --domain 231 --clock sim:scenario:2)
set_tests_properties(cli_monitor_scenario_clock_without_scenario PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "monitor: --clock: 'scenario' needs a --scenario")
# Per-vehicle sources and arguments reach the services' command lines (--dry-run starts nothing).
set(_sources_manifest "${CMAKE_CURRENT_SOURCE_DIR}/tests/manifests/sources.yaml")
foreach(_case IN ITEMS
    "chief_gnss|chief/gnss: [^\n]* gnss --vehicle chief [^\n]*--cdgnss --source rinex:absent_chief.obs,absent.nav --replay-speed 0\n"
    "chief_vision|chief/vision: [^\n]* vision --vehicle chief [^\n]*--frames images:/[^\n]*/tests/manifests/\\.\n"
    "deputy_gnss|deputy1/gnss: [^\n]* gnss --vehicle deputy1 [^\n]*--dds fastdds [^\n]*--source tcp:127.0.0.1:5000 --format ubx\n")
  string(REPLACE "|" ";" _pair "${_case}")
  list(GET _pair 0 _name)
  list(GET _pair 1 _regex)
  add_test(NAME cli_launch_sources_${_name} COMMAND coopnav launch ${_sources_manifest} --dry-run)
  set_tests_properties(cli_launch_sources_${_name} PROPERTIES LABELS unit TIMEOUT 30 PASS_REGULAR_EXPRESSION "${_regex}")
endforeach()
add_test(NAME cli_launch_bad_sources
  COMMAND coopnav launch ${CMAKE_CURRENT_SOURCE_DIR}/tests/manifests/bad_sources.yaml --dry-run)
set_tests_properties(cli_launch_bad_sources PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "vehicles/chief/sources: 'estimator' takes no source")

# Helper programs of the multi-process tests: bus participants built on the services' swarm code.
function(coopnav_test_program name source)
  add_executable(${name} ${source} swarm.cpp)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_compile_options(${name} PRIVATE ${COOPNAV_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE coopnav::gnss coopnav::sim coopnav::bus coopnav::service_common yaml-cpp CLI11::CLI11)
endfunction()

# A misbehaving participant for the bad-input test (garbage, wrong vehicle, shifted stamps).
coopnav_test_program(coopnav_rogue tests/rogue_publisher.cpp)

# Restarts of vision and estimator, the rogue publisher, live against batch accuracy.
coopnav_test(NAME swarm_robustness_tests LABEL multiprocess TIMEOUT 150
  SOURCES tests/swarm_robustness_test.cpp
  LIBS coopnav::test_support)
target_compile_definitions(swarm_robustness_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_ROGUE_EXE="$<TARGET_FILE:coopnav_rogue>" COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(swarm_robustness_tests coopnav coopnav_rogue)

# The estimator aligning from its vehicle's own sensors (--align sensors): cooperative heading,
# magnetometer fallback, no fix.
coopnav_test(NAME alignment_multiprocess_tests LABEL multiprocess TIMEOUT 150
  SOURCES tests/alignment_multiprocess_test.cpp
  LIBS coopnav::test_support)
target_compile_definitions(alignment_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(alignment_multiprocess_tests coopnav)

# Real receiver sources: RINEX pair replay with the chief's CDGNSS against the batch engine,
# UBX over TCP and over a pseudo-terminal, corrupt streams counted.
coopnav_test_program(coopnav_source_listener tests/source_listener.cpp)
coopnav_test(NAME source_multiprocess_tests LABEL multiprocess TIMEOUT 120
  SOURCES tests/source_multiprocess_test.cpp
  LIBS coopnav::gnss)
target_compile_definitions(source_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_LISTENER_EXE="$<TARGET_FILE:coopnav_source_listener>" COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(source_multiprocess_tests coopnav coopnav_source_listener)

# gnss/raw conversions at the bus edge (round trip, bad input counted), source syntax, IMU logs.
coopnav_test(NAME cli_unit_tests LABEL unit
  SOURCES tests/raw_messages_test.cpp tests/receiver_source_test.cpp tests/imu_log_test.cpp tests/vehicle_config_test.cpp
          receiver_source.cpp imu_log.cpp vehicle_config.cpp
  LIBS coopnav::gnss coopnav::estimator coopnav::sim coopnav::msgs coopnav::service_common coopnav::estimator_service
       coopnav::test_support yaml-cpp)
target_include_directories(cli_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cli_unit_tests PRIVATE COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A real vehicle end to end: the walk recording through gnss, sensors and estimator processes.
coopnav_test(NAME vehicle_chain_multiprocess_tests LABEL multiprocess TIMEOUT 180
  SOURCES tests/vehicle_chain_test.cpp
  LIBS coopnav::gnss)
target_compile_definitions(vehicle_chain_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(vehicle_chain_multiprocess_tests coopnav)

# --log-format json: every log line of a service is a JSON object (here the refusal of a start
# without a scenario or vehicle file).
add_test(NAME cli_log_format_json COMMAND coopnav estimator --vehicle chief --log-format json)
set_tests_properties(cli_log_format_json PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "^\\{\"unix_ns\":[0-9]+,\"service\":\"estimator\",\"level\":\"error\",\"msg\":\"needs --scenario \\(simulation\\) or --vehicle-config \\(a real vehicle\\)\"\\}\n$")

# Flight records: a live swarm recorded, read by the reference reader, replayed bit-identically;
# a killed recorder recovered; a write error reported (ctest -R mcap).
coopnav_test(NAME mcap_multiprocess_tests LABEL multiprocess TIMEOUT 400
  SOURCES tests/mcap_multiprocess_test.cpp
  LIBS coopnav::test_support coopnav::record)
target_compile_definitions(mcap_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(mcap_multiprocess_tests coopnav)

# The monitor's Foxglove live view: a live swarm seen through @foxglove/ws-protocol's client
# (ctest -R foxglove).
coopnav_test(NAME foxglove_multiprocess_tests LABEL multiprocess TIMEOUT 240
  SOURCES tests/foxglove_multiprocess_test.cpp
  LIBS coopnav::test_support)
target_compile_definitions(foxglove_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(foxglove_multiprocess_tests coopnav)

# Health per service: a killed service reported within 2 s (ctest -R health).
coopnav_test(NAME health_multiprocess_tests LABEL multiprocess TIMEOUT 180
  SOURCES tests/health_multiprocess_test.cpp
  LIBS coopnav::test_support)
target_compile_definitions(health_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(health_multiprocess_tests coopnav)

# Trajectory files on disk: a SIGKILLed estimator loses at most the last second and its restart
# appends; /dev/full and a file size limit reported on vehicle/status, the estimator flying on.
coopnav_test(NAME trajectory_multiprocess_tests LABEL multiprocess TIMEOUT 300
  SOURCES tests/trajectory_multiprocess_test.cpp
  LIBS coopnav::test_support)
target_compile_definitions(trajectory_multiprocess_tests PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>"
  COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COOPNAV_LISTENER_EXE="$<TARGET_FILE:coopnav_source_listener>")
add_dependencies(trajectory_multiprocess_tests coopnav coopnav_source_listener)

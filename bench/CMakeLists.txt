coopnav_benchmark(NAME bench_foundation
  SOURCES foundation_bench.cpp
  LIBS coopnav::estimator coopnav::gnss coopnav::test_support)

coopnav_benchmark(NAME bench_estimator
  SOURCES estimator_bench.cpp
  LIBS coopnav::estimator)
target_include_directories(bench_estimator PRIVATE ${PROJECT_SOURCE_DIR}/estimator/tests)

coopnav_benchmark(NAME bench_gnss
  SOURCES gnss_bench.cpp
  LIBS coopnav::gnss coopnav::rtklib coopnav::test_support)
target_include_directories(bench_gnss PRIVATE ${PROJECT_SOURCE_DIR}/gnss/src)

coopnav_benchmark(NAME bench_sim
  SOURCES sim_bench.cpp
  LIBS coopnav::sim coopnav::gnss coopnav::test_support)

# The plain vendor ping-pong (bench_bus's baseline): the bus's envelope and QoS
# through each vendor's own API.
add_library(coopnav_bench_plain_pingpong STATIC plain_pingpong.cpp)
target_compile_options(coopnav_bench_plain_pingpong PRIVATE ${COOPNAV_WARNINGS})
target_link_libraries(coopnav_bench_plain_pingpong PUBLIC coopnav::bus
  PRIVATE coopnav_envelope_cyclone coopnav_envelope_fastdds CycloneDDS::ddsc fastrtps fastcdr)
add_executable(bench_plain_echo plain_echo.cpp)
set_target_properties(bench_plain_echo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
target_compile_options(bench_plain_echo PRIVATE ${COOPNAV_WARNINGS})
target_link_libraries(bench_plain_echo PRIVATE coopnav_bench_plain_pingpong)

coopnav_benchmark(NAME bench_bus
  SOURCES bus_bench.cpp
  LIBS coopnav::bus coopnav_bus_test_support coopnav::test_support coopnav_bench_plain_pingpong)
target_compile_definitions(bench_bus PRIVATE COOPNAV_BUS_PROBE="$<TARGET_FILE:bus_probe>"
  COOPNAV_PLAIN_ECHO="$<TARGET_FILE:bench_plain_echo>")
add_dependencies(bench_bus bus_probe bench_plain_echo)

coopnav_benchmark(NAME bench_vision
  SOURCES vision_bench.cpp
  LIBS coopnav::vision coopnav::opencv)

# The live swarm as processes: end-to-end latency and the chief's CPU with 1, 4, 16 deputies.
coopnav_benchmark(NAME bench_swarm
  SOURCES swarm_bench.cpp
  LIBS coopnav::test_support)
target_compile_definitions(bench_swarm PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>" COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_swarm coopnav)

# The MCAP writer's and the recorder's throughput.
coopnav_benchmark(NAME bench_record
  SOURCES record_bench.cpp
  LIBS coopnav::record coopnav::bus coopnav::msgs coopnav_bus_test_support)

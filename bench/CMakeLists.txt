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

coopnav_benchmark(NAME bench_bus
  SOURCES bus_bench.cpp
  LIBS coopnav::bus coopnav_bus_test_support coopnav::test_support)
target_compile_definitions(bench_bus PRIVATE COOPNAV_BUS_PROBE="$<TARGET_FILE:bus_probe>")
add_dependencies(bench_bus bus_probe)

coopnav_benchmark(NAME bench_vision
  SOURCES vision_bench.cpp
  LIBS coopnav::vision coopnav::opencv)

# The live swarm as processes: end-to-end latency and the chief's CPU with 1, 4, 16 deputies.
coopnav_benchmark(NAME bench_swarm
  SOURCES swarm_bench.cpp
  LIBS coopnav::test_support)
target_compile_definitions(bench_swarm PRIVATE COOPNAV_EXE="$<TARGET_FILE:coopnav>" COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_swarm coopnav)

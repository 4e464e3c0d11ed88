coopnav_benchmark(NAME bench_foundation
  SOURCES foundation_bench.cpp
  LIBS coopnav::estimator coopnav::gnss coopnav::test_support)

coopnav_benchmark(NAME bench_estimator
  SOURCES estimator_bench.cpp
  LIBS coopnav::estimator)
target_include_directories(bench_estimator PRIVATE ${PROJECT_SOURCE_DIR}/estimator/tests)

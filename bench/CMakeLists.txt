coopnav_benchmark(NAME bench_foundation
  SOURCES foundation_bench.cpp
  LIBS coopnav::estimator coopnav::gnss coopnav::test_support)

coopnav_benchmark(NAME bench_vision
  SOURCES vision_bench.cpp
  LIBS coopnav::vision)

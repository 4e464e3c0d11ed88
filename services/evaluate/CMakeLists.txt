# The evaluator of simulated runs: truth scoring and the non-cooperative comparison, outside the
# flight services.
coopnav_library(NAME evaluate_service
  SOURCES src/evaluator.cpp
  PUBLIC_LIBS coopnav::estimator_service coopnav::bus)

# The live == batch golden test: the in-process live swarm on the step clock against the batch
# runner, same scenario and seed (docs/sim.md says what it compares).
coopnav_test(NAME sim_live_tests LABEL integration TIMEOUT 300
  SOURCES live_batch_test.cpp
  LIBS coopnav::sim_live coopnav::estimator_service coopnav::sensors_service coopnav::msgs)
target_compile_definitions(sim_live_tests PRIVATE COOPNAV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
# The soak: 2 simulated hours, 8 deputies joining and leaving (docs/soak.md).
coopnav_test(NAME sim_live_soak_tests LABEL integration TIMEOUT 600
  SOURCES soak_test.cpp
  LIBS coopnav::sim_live coopnav::estimator_service coopnav::sensors_service coopnav::msgs)
target_compile_definitions(sim_live_soak_tests PRIVATE
  COOPNAV_SOAK_SCENARIO="${CMAKE_CURRENT_SOURCE_DIR}/soak_8_deputies_2h.yaml")

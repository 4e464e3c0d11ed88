coopnav_test(NAME sim_unit_tests LABEL unit
  SOURCES consistency_test.cpp formation_test.cpp formations_batch_test.cpp trajectory_test.cpp scenario_test.cpp sensors_test.cpp batch_test.cpp paper_judgement_test.cpp data_dir_test.cpp
  LIBS coopnav::sim)
target_compile_definitions(sim_unit_tests PRIVATE COOPNAV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")

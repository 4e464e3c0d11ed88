add_executable(coopnav
  main.cpp
  spp_command.cpp
  dds_check_command.cpp
  sim_command.cpp
  paper_command.cpp)
target_compile_options(coopnav PRIVATE ${COOPNAV_WARNINGS})
target_compile_definitions(coopnav PRIVATE COOPNAV_VERSION="${PROJECT_VERSION}")
target_compile_definitions(coopnav PRIVATE COOPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coopnav PRIVATE coopnav::gnss coopnav::sim coopnav::bus CLI11::CLI11)

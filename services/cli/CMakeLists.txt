add_executable(coopnav
  main.cpp
  spp_command.cpp
  dds_check_command.cpp)
target_compile_options(coopnav PRIVATE ${COOPNAV_WARNINGS})
target_compile_definitions(coopnav PRIVATE COOPNAV_VERSION="${PROJECT_VERSION}")
target_link_libraries(coopnav PRIVATE coopnav::gnss coopnav::bus CLI11::CLI11)

# Cross-cutting tests: third-party wiring here; multi-process and multi-host
# tests join them as the services arrive. Library unit tests sit next to each library.
coopnav_test(NAME wiring_tests LABEL unit
  SOURCES wiring/wiring_test.cpp
  LIBS Eigen3::Eigen coopnav::opencv coopnav::geographiclib coopnav::msgs)

# The installed tree: `cmake --install` into a temporary prefix, coopnav sim run from there.
add_test(NAME install_relocatable
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_relocatable PROPERTIES LABELS integration TIMEOUT 120)

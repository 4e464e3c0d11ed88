# Cross-cutting tests: third-party wiring here; multi-process and multi-host
# tests join them as the services arrive. Library unit tests sit next to each library.
coopnav_test(NAME wiring_tests LABEL unit
  SOURCES wiring/wiring_test.cpp
  LIBS Eigen3::Eigen coopnav::opencv coopnav::geographiclib coopnav::msgs)

# The installed tree: `cmake --install` into a temporary prefix, coopnav sim run from there.
add_test(NAME install_relocatable
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_relocatable PROPERTIES LABELS integration TIMEOUT 120)

# The services libraries fly without a scenario: this fails when one of them loads coopnav::sim.
set(_service_libraries)
foreach(_lib IN ITEMS bus service_common service_json estimator_service evaluate_service gnss_service
                      monitor_service sensors_service vision_service)
  list(APPEND _service_libraries $<TARGET_FILE:coopnav_${_lib}>)
endforeach()
add_test(NAME services_do_not_link_sim
  COMMAND sh -c "for f in \"$@\"; do if ldd \"$f\" | grep -q libcoopnav_sim; then echo \"$f loads coopnav::sim\"; exit 1; fi; done; echo \"$# services libraries, none loads coopnav::sim\""
          sh ${_service_libraries})
set_tests_properties(services_do_not_link_sim PROPERTIES LABELS unit TIMEOUT 30)

# Cross-cutting tests: third-party wiring here; multi-process and multi-host
# tests join them as the services arrive. Library unit tests sit next to each library.
coopnav_test(NAME wiring_tests LABEL unit
  SOURCES wiring/wiring_test.cpp
  LIBS Eigen3::Eigen coopnav::opencv coopnav::geographiclib coopnav::msgs)

# The installed tree: `cmake --install` into a temporary prefix, coopnav sim run from there.
add_test(NAME install_relocatable
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_relocatable PROPERTIES LABELS integration TIMEOUT 120)

# The flight path holds no simulator: no services library loads libcoopnav_sim (checked on the
# built files, so that a link added anywhere, directly or through another library, fails it).
set(_service_libraries)
foreach(_lib bus service_common service_json service_reasons estimator_core estimator_service evaluate_service
             gnss_service monitor_service sensors_service vision_service launch record trajectory web)
  if(TARGET coopnav_${_lib})
    list(APPEND _service_libraries $<TARGET_FILE:coopnav_${_lib}>)
  endif()
endforeach()
add_test(NAME services_without_sim
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/wiring/check_services_without_sim.sh ${_service_libraries})
set_tests_properties(services_without_sim PROPERTIES LABELS unit TIMEOUT 60)

# The standard Foxglove .proto files checked in under idl/proto/foxglove/ are what the pinned
# npm @foxglove/schemas generates (skipped, status 77, when tests/js/node_modules is absent).
add_test(NAME foxglove_schemas_match
  COMMAND sh -c "test -d '${CMAKE_CURRENT_SOURCE_DIR}/js/node_modules/@foxglove/schemas' || exit 77; exec node '${CMAKE_CURRENT_SOURCE_DIR}/js/foxglove_protos.cjs' '${PROJECT_SOURCE_DIR}/idl/proto/foxglove' --check")
set_tests_properties(foxglove_schemas_match PROPERTIES LABELS unit TIMEOUT 60 SKIP_RETURN_CODE 77)

# Reports through real libraries: every command's summary parsed by a strict JSON parser (node's
# JSON.parse), a NaN written as null included.
add_test(NAME reports_summary_json_strict
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reports/check_summaries.sh $<TARGET_FILE:coopnav> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/reports_summary_json)
set_tests_properties(reports_summary_json_strict PROPERTIES LABELS integration TIMEOUT 180)

# scripts/plot (python3-matplotlib) draws the bias and attitude error figures from coopnav sim's CSVs.
add_test(NAME reports_plot_figures
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reports/check_plot.sh $<TARGET_FILE:coopnav> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/reports_plot_figures)
set_tests_properties(reports_plot_figures PROPERTIES LABELS integration TIMEOUT 120)

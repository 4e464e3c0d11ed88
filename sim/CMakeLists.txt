coopnav_library(NAME sim
  SOURCES
    src/formation.cpp
    src/consistency.cpp
    src/trajectory.cpp
    src/scenario.cpp
    src/sensors.cpp
    src/batch.cpp
    src/report.cpp
    src/paper.cpp
    src/cdgnss_chain.cpp
    src/raw_observables.cpp
    src/camera_chain.cpp
    src/initial_estimate.cpp
    src/chief_estimator.cpp
    src/data_dir.cpp
  PUBLIC_LIBS coopnav::estimator coopnav::estimator_core coopnav::gnss coopnav::vision coopnav::trajectory
  PRIVATE_LIBS yaml-cpp coopnav::geographiclib coopnav::opencv Threads::Threads nlohmann_json::nlohmann_json)

# Relative (bin -> share/coopnav), so that the library names no source, build or install path.
target_compile_definitions(coopnav_sim PRIVATE COOPNAV_DATA_FROM_BIN="${COOPNAV_DATA_FROM_BIN}")

add_subdirectory(tests)
add_subdirectory(live)

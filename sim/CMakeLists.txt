coopnav_library(NAME sim
  SOURCES
    src/formation.cpp
    src/trajectory.cpp
    src/scenario.cpp
    src/sensors.cpp
    src/batch.cpp
    src/report.cpp
    src/plot.cpp
    src/paper.cpp
    src/cdgnss_chain.cpp
    src/raw_observables.cpp
    src/camera_chain.cpp
    src/initial_estimate.cpp
  PUBLIC_LIBS coopnav::estimator coopnav::gnss coopnav::vision
  PRIVATE_LIBS yaml-cpp coopnav::geographiclib coopnav::opencv Threads::Threads)

add_subdirectory(tests)

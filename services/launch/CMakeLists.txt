# The launcher (coopnav launch) as a library: the swarm manifest, the supervisor's decisions
# (restart policy, scheduled join/leave, add/remove requests, the summary) as plain functions of
# events and clocks, and the thin POSIX layer that runs them on processes. No coopnav::sim: the
# command reads the scenario and hands over what the supervisor needs of it.
coopnav_library(NAME launch
  SOURCES src/manifest.cpp src/control.cpp src/supervisor.cpp src/processes.cpp
  PRIVATE_LIBS yaml-cpp)
add_subdirectory(tests)

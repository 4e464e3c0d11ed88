# The launcher without processes: every shipped manifest, invalid manifests and their named
# errors, the supervisor's decisions on events and clocks, control requests, the summary.
coopnav_test(NAME launch_unit_tests LABEL unit TIMEOUT 30
  SOURCES manifest_test.cpp supervisor_test.cpp control_test.cpp
  LIBS coopnav::launch coopnav::sim)

# The POSIX layer on real processes (/bin/sh): output prefixed by label, exit statuses, signals,
# restarts by the supervisor's decisions, the control FIFO.
coopnav_test(NAME launch_process_tests LABEL multiprocess TIMEOUT 60
  SOURCES processes_test.cpp
  LIBS coopnav::launch)


# What every service shares at the bus edge: conversions between the gnss library's types and
# coopnav.v1 messages.
coopnav_library(NAME service_common
  SOURCES src/raw_messages.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::msgs)
# JSON lines for the services' machine-readable output (--json, --log-format json); no dependency.
coopnav_library(NAME service_json
  SOURCES src/json_line.cpp)

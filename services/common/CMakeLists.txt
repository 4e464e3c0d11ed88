# What every service shares: conversions between the gnss library's types and coopnav.v1
# messages at the bus edge, and the log (text or JSON lines).
coopnav_library(NAME service_common
  SOURCES src/raw_messages.cpp src/log.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::msgs)
# JSON lines for the services' machine-readable output (--json, --log-format json); strings
# escaped by nlohmann-json.
coopnav_library(NAME service_json
  SOURCES src/json_line.cpp
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
# Refusals counted per reason id: every service core's (no dependency, so that a core stays free of
# DDS and Protobuf).
coopnav_library(NAME service_reasons
  SOURCES src/reason_counts.cpp)
# Output files written while flying (append, synced, write errors counted) and the trajectory
# formats other tools read: csv, TUM (evo), RTKLIB .pos (rtkplot).
coopnav_library(NAME trajectory
  SOURCES src/output_file.cpp src/trajectory.cpp
  PUBLIC_LIBS coopnav::core Eigen3::Eigen
  PRIVATE_LIBS coopnav::gnss coopnav::msgs)
add_subdirectory(tests)

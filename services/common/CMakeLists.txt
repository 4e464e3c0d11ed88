# What every service shares: conversions between the gnss library's types and coopnav.v1
# messages at the bus edge, and the log (text or JSON lines).
coopnav_library(NAME service_common
  SOURCES src/raw_messages.cpp src/log.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::msgs)
add_subdirectory(tests)

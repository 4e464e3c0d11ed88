# The vision service as a library: the core (typed inputs and outputs, no bus), its bus adapter
# and the frame feed of real sources. No coopnav::sim: it flies without a scenario.
coopnav_library(NAME vision_service
  SOURCES
    src/core.cpp
    src/node.cpp
    src/frame_feed.cpp
  PUBLIC_LIBS coopnav::vision coopnav::bus
  PRIVATE_LIBS coopnav::msgs)

add_subdirectory(tests)

# The ground station's HTTP + WebSocket server (Boost.Beast, header-only in libboost-dev): static
# files and WebSocket sessions with bounded per-client queues. No DDS, no Protobuf.
find_package(Boost 1.74 REQUIRED)
coopnav_library(NAME web
  SOURCES src/server.cpp
  PRIVATE_LIBS Boost::boost Threads::Threads)
add_subdirectory(tests)

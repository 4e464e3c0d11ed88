# Flight records: the MCAP writer and reader (no DDS, no Protobuf), the schemas, the recorder
# (the bus adapter of `coopnav record`) and the player (replay on the bus).
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
coopnav_library(NAME record
  SOURCES src/records.cpp src/mcap_writer.cpp src/mcap_reader.cpp src/schemas.cpp src/recorder.cpp src/player.cpp
    src/raw_subscription.cpp src/standard.cpp
  PUBLIC_LIBS coopnav::bus
  PRIVATE_LIBS coopnav::msgs coopnav::core ZLIB::ZLIB PkgConfig::ZSTD)
add_subdirectory(tests)

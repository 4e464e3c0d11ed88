# The bus: the one API through which services publish and subscribe, with a
# Cyclone DDS and a Fast DDS backend, both always built.
file(READ ${PROJECT_SOURCE_DIR}/deploy/dds/loopback/cyclonedds.xml COOPNAV_CYCLONE_XML)
file(READ ${PROJECT_SOURCE_DIR}/deploy/dds/loopback/fastdds.xml COOPNAV_FASTDDS_XML)
configure_file(src/loopback_configs.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/loopback_configs.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/deploy/dds/loopback/cyclonedds.xml
  ${PROJECT_SOURCE_DIR}/deploy/dds/loopback/fastdds.xml)

coopnav_library(NAME bus
  SOURCES
    src/vendor.cpp
    src/probe.cpp
    src/probe_cyclone.cpp
    src/probe_fastdds.cpp
    src/topics.cpp
    src/bus.cpp
    src/endpoints.cpp
    src/cyclone_backend.cpp
    src/fastdds_backend.cpp
    src/inproc_backend.cpp
    src/status_counters.cpp
  PUBLIC_LIBS coopnav::msgs Threads::Threads
  PRIVATE_LIBS coopnav_envelope_cyclone coopnav_envelope_fastdds CycloneDDS::ddsc fastrtps fastcdr)
target_include_directories(coopnav_bus PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_subdirectory(tests)

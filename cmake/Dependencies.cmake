# Every third-party dependency, found once. All come from Debian's archive
# (scripts/setup installs them); rtklib.h comes from Debian's rtklib source package.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(Protobuf REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)  # reports: summary.json, JSON strings
include(RTKLIB)

# Debian's GeographicLib module gives variables, not a target.
if(NOT TARGET coopnav::geographiclib)
  add_library(coopnav::geographiclib INTERFACE IMPORTED)
  target_include_directories(coopnav::geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(coopnav::geographiclib INTERFACE ${GeographicLib_LIBRARIES})
endif()

# OpenCV's config adds its include dirs without SYSTEM; wrap it.
if(NOT TARGET coopnav::opencv)
  add_library(coopnav::opencv INTERFACE IMPORTED)
  target_include_directories(coopnav::opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(coopnav::opencv INTERFACE ${OpenCV_LIBS})
endif()

coopnav_library(NAME vision
  SOURCES
    src/association.cpp
    src/azel.cpp
    src/pan_tilt_head.cpp
    src/calibration_io.cpp
    src/camera_model.cpp
    src/detector.cpp
    src/frame_source.cpp
    src/image.cpp
    src/renderer.cpp
    src/search_window.cpp
    src/temporal_background.cpp
    src/tracker.cpp
  PUBLIC_LIBS coopnav::core Eigen3::Eigen
  PRIVATE_LIBS coopnav::opencv yaml-cpp)

add_subdirectory(tests)

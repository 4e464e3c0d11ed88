coopnav_library(NAME vision
  SOURCES
    src/azel.cpp
    src/calibration_io.cpp
    src/camera_model.cpp
    src/detector.cpp
    src/image.cpp
    src/renderer.cpp
    src/temporal_background.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS coopnav::opencv yaml-cpp)

add_subdirectory(tests)

coopnav_test(NAME vision_unit_tests LABEL unit
  SOURCES camera_model_test.cpp calibration_io_test.cpp detector_test.cpp tracker_test.cpp
  LIBS coopnav::vision coopnav::opencv)
# cv::VideoCapture's backends (GStreamer plugins, libusb) leak at process exit; LeakSanitizer
# would fail these tests for memory that is not ours. Address and UB checks stay on.
coopnav_test(NAME vision_frame_source_tests LABEL unit
  SOURCES frame_source_test.cpp
  LIBS coopnav::vision coopnav::opencv
  SANITIZER_ENVIRONMENT ASAN_OPTIONS=detect_leaks=0)

coopnav_test(NAME vision_unit_tests LABEL unit
  SOURCES camera_model_test.cpp calibration_io_test.cpp detector_test.cpp tracker_test.cpp frame_source_test.cpp
  LIBS coopnav::vision coopnav::opencv)

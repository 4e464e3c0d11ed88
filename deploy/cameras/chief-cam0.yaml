# The chief's camera, ROS camera_info format (camera_calibration_parsers): a 640x480 machine-vision
# camera with a 12 mm lens (about 0.07 deg per pixel). `coopnav vision --vehicle-config
# deploy/vehicles/chief-camera.yaml` reads it through the vehicle file's camera.calibration;
# OpenCV YAML and Kalibr camchain files are read the same way (docs/vision.md).
image_width: 640
image_height: 480
camera_name: chief_cam0
camera_matrix:
  rows: 3
  cols: 3
  data: [800.0, 0, 319.5, 0, 800.0, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.05, 0.01, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [800.0, 0, 319.5, 0, 0, 800.0, 239.5, 0, 0, 0, 1, 0]

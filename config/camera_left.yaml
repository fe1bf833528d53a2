# Intrinsic calibration of the left position camera (camera_calibration / CameraInfo format).
# 640x480, plumb_bob distortion D = [k1, k2, t1, t2, k3]; monocular: R = I, P = [K | 0].
image_width: 640
image_height: 480
camera_name: stereo_left
camera_matrix:
  rows: 3
  cols: 3
  data: [400.0, 0.0, 321.5, 0.0, 400.5, 238.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.08, 0.02, 0.0005, -0.0003, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [400.0, 0.0, 321.5, 0.0, 0.0, 400.5, 238.0, 0.0, 0.0, 0.0, 1.0, 0.0]

# Intrinsic calibration of the right position camera (camera_calibration / CameraInfo format).
# 640x480, plumb_bob distortion D = [k1, k2, t1, t2, k3]; monocular: R = I, P = [K | 0].
image_width: 640
image_height: 480
camera_name: stereo_right
camera_matrix:
  rows: 3
  cols: 3
  data: [401.0, 0.0, 318.0, 0.0, 400.8, 241.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.075, 0.018, -0.0004, 0.0002, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [401.0, 0.0, 318.0, 0.0, 0.0, 400.8, 241.5, 0.0, 0.0, 0.0, 1.0, 0.0]

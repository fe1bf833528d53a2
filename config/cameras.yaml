# The position vision rig (001 section II): the static cameras that watch the whole table.
# One entry per camera (at least two):
#   name:        camera name; topics /<name>/image_raw and /<name>/camera_info
#   frame_id:    its REP-103 optical frame (z forward, x right, y down), published by tf2
#                as a static transform table -> frame_id
#   calibration: camera_calibration YAML with the intrinsics, relative to this file
#   position:    optical centre in the `table` frame [m]
#   orientation: rotation of the optical frame in `table`, quaternion [qx, qy, qz, qw]
# Default rig: one camera high on each side of the table, just behind the net on the robot's
# half, both looking at (-0.15, 0, 0.15); the rays meet at about 100 degrees at the centre.
cameras:
  - name: camera_left
    frame_id: camera_left_optical
    calibration: camera_left.yaml
    position: [-0.3, 2.8, 1.9]
    orientation: [-0.023398580, 0.874173297, -0.484876389, 0.012978455]
  - name: camera_right
    frame_id: camera_right_optical
    calibration: camera_right.yaml
    position: [-0.3, -2.8, 1.9]
    orientation: [-0.874173297, 0.023398580, -0.012978455, 0.484876389]

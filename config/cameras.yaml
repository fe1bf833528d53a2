# Static camera frames broadcast on tf2 (parent -> frame), REP-103 optical frames (z forward,
# x right, y down). translation [m], rotation as a quaternion [x, y, z, w] of the frame in its
# parent. Entries with a `calibration` (camera_calibration YAML, relative to this file) are the
# position cameras of the stereo triangulation (001 section II); `name` (default: the frame
# without "_optical") names their topics /<name>/image_raw and /<name>/camera_info.
# Default position rig: one camera high on each side of the table, just behind the net on the
# robot's half, both looking at (-0.15, 0, 0.15); their rays meet at about 100 degrees over the
# table (a wide baseline: triangulation RMSE about 1 mm at 640x480), and two pan-tilt
# long-lens heads beside the table (their base frames; joints are dynamic).
cameras:
  - frame: stereo_left_optical
    parent: table
    name: stereo_left
    calibration: camera_left.yaml
    translation: [-0.3, 2.8, 1.9]
    rotation: [-0.023398580, 0.874173297, -0.484876389, 0.012978455]
  - frame: stereo_right_optical
    parent: table
    name: stereo_right
    calibration: camera_right.yaml
    translation: [-0.3, -2.8, 1.9]
    rotation: [-0.874173297, 0.023398580, -0.012978455, 0.484876389]
  - frame: pan_tilt_left_base
    parent: table
    translation: [0.0, 1.3, 0.9]
    rotation: [0.0, 0.0, 0.0, 1.0]
  - frame: pan_tilt_right_base
    parent: table
    translation: [0.0, -1.3, 0.9]
    rotation: [0.0, 0.0, 0.0, 1.0]

# Static camera frames broadcast on tf2 (parent -> frame), REP-103 optical frames (z forward,
# x right, y down). translation [m], rotation as a quaternion [x, y, z, w] of the frame in its
# parent. The default rig: a stereo pair behind the robot's end line looking along +x, 2.2 m up,
# and two pan-tilt long-lens heads beside the table (their base frames; joints are dynamic).
cameras:
  - frame: stereo_left_optical
    parent: table
    translation: [-2.2, 0.3, 1.6]
    # optical z along +x tilted 25 deg down, x toward -y, y down
    rotation: [-0.5964, 0.5964, -0.3799, 0.3799]
  - frame: stereo_right_optical
    parent: table
    translation: [-2.2, -0.3, 1.6]
    rotation: [-0.5964, 0.5964, -0.3799, 0.3799]
  - frame: pan_tilt_left_base
    parent: table
    translation: [0.0, 1.3, 0.9]
    rotation: [0.0, 0.0, 0.0, 1.0]
  - frame: pan_tilt_right_base
    parent: table
    translation: [0.0, -1.3, 0.9]
    rotation: [0.0, 0.0, 0.0, 1.0]

# rotrax job file: waypoints from CMU motion capture (the dance root orientation, near XYZ gimbal
# lock, with Euler wraps). `rotrax check config/plan_amc_example.yaml`. Times come from the
# frames (every 21st frame at 120 Hz); limits.enforce: stretch slows segments that are too fast.
trajectory:
  method: bezier
  rate_hz: 500
  euler: xyz                     # the AMC convention: R = Rz Ry Rx (static axes)
  limits: {max_angular_velocity: 6.0, max_angular_acceleration: 60.0, enforce: stretch}
  waypoints_amc: {file: ../tests/data/mocap/131_04-dance.amc, bone: root, every: 21, fps: 120, first: 441, count: 8}

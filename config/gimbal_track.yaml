# Online demo (issue 14): the pan-tilt head of gimbal_pan_tilt.yaml follows a subject whose
# orientation arrives 50 times a second over UDP. In two terminals:
#   build/rotrax run config/gimbal_track.yaml --targets udp:127.0.0.1:5005 --report track.json
#   build/rotrax-sim-target --udp 127.0.0.1:5005 --duration 20 --stop
# (the subject moves on a figure of eight; `--stop` ends the run with a stop along the path).
# Line format and the online: section: README "Online motion".

trajectory:
  rate_hz: 1000            # [Hz] control rate
  euler: ZYX
  # Held until the first target arrives: straight ahead.
  waypoints:
    - {t: 0.0, quat: [1, 0, 0, 0]}
    - {t: 0.1, quat: [1, 0, 0, 0]}

mount:
  joints:
    - {name: pan, axis: z, min: -2.967, max: 2.967, max_velocity: 3.0}   # +-170 deg
    - {name: tilt, axis: y, min: -1.571, max: 1.571, max_velocity: 3.0}  # +-90 deg

controller:
  path_tolerance: 0.2      # [rad] per joint
  target_timeout: 1.0      # [s] no target for this long: stop along the path (0 = off)

# What the stream may do: the limits of the motion toward each target, and targets outside the
# mount's joint limits are refused (or: clamp).
online:
  max_angular_velocity: 2.5       # [rad/s]
  max_angular_acceleration: 15.0  # [rad/s^2]
  max_angular_jerk: 300.0         # [rad/s^3]
  follow: true
  allow_plan: false
  out_of_limits: refuse

backend:
  type: sim
  stream: joints
  servo:
    bandwidth_hz: 30.0
    max_velocity: 3.0
    max_acceleration: 40.0

# The default demo: a camera pan-tilt head on the simulated backend, sweeping through a handful
# of orientation waypoints. Run it with:
#   build/rotrax run config/gimbal_pan_tilt.yaml [--report run.json] [--log run.csv]
#   build/rotrax plot run.csv -o run.png
# Units: radians and seconds, except where a key says degrees. Axes: ROS REP 103 (x forward,
# y left, z up), so a positive tilt (about y) looks down and a positive pan (about z) looks left.

trajectory:
  method: bezier           # bezier (C1-smooth through the waypoints) or slerp (piecewise great arcs)
  ends: rest               # start and stop at rest (omega = 0 at both ends); lecture = the reference end rule
  rate_hz: 1000            # [Hz] control rate: the sampler's tick and the loop's period
  euler: ZYX               # convention of the Euler angles in setpoints and logs (rotating z, y, x)
  limits:
    max_angular_velocity: 2.0       # [rad/s] certified at every instant
    max_angular_acceleration: 12.0  # [rad/s^2]
    enforce: stretch                # stretch the given times until the curve complies (or: error)
  # Where the camera looks, as yaw (pan), pitch (tilt), roll about the rotating z, y, x axes.
  # The head has no roll joint, so every waypoint has roll 0.
  waypoints:
    - {t: 0.0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}      # straight ahead
    - {t: 1.0, euler: {seq: ZYX, angles: [45, -15, 0], degrees: true}}   # up and to the left
    - {t: 2.0, euler: {seq: ZYX, angles: [45, 25, 0], degrees: true}}    # down on the left
    - {t: 3.2, euler: {seq: ZYX, angles: [-45, 25, 0], degrees: true}}   # across to the right
    - {t: 4.2, euler: {seq: ZYX, angles: [-45, -15, 0], degrees: true}}  # up on the right
    - {t: 5.2, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}      # back home

# The head's joints: pan about z, then tilt about the new (rotated) y axis.
mount:
  joints:
    - {name: pan, axis: z, min: -2.967, max: 2.967, max_velocity: 3.0}   # +-170 deg
    - {name: tilt, axis: y, min: -1.571, max: 1.571, max_velocity: 3.0}  # +-90 deg

# Safety and timing of the control loop (all optional; these are the defaults unless noted).
controller:
  path_tolerance: 0.1      # [rad] per joint (one value, a list, or {pan: .., tilt: ..}); 0 = off
  goal_tolerance: 0.002    # (default) [rad] settle within this at the end...
  goal_time: 0.5           # (default) [s] ...at most this long after the plan's end
  start_tolerance: 0.05    # [rad] refuse to start if the head is further than this from the plan start
  watchdog_cycles: 20      # cycles in a row without fresh feedback -> controlled stop
  stop:
    policy: decelerate     # on a fault or Ctrl-C: ramp down within `deceleration` (or: hold)
    deceleration: 20.0     # [rad/s^2]
    hold_time: 0.05        # [s] hold the final command before stop()
  realtime:
    enabled: false         # true: SCHED_FIFO, mlockall, CPU affinity (a note if not permitted)
    priority: 80
    lock_memory: true
    cpu: -1                # -1: any CPU

# The backend: a simulated servo per joint (type: can / modbus drive real hardware).
backend:
  type: sim
  stream: joints           # joints (needs the mount) or euler
  servo:
    bandwidth_hz: 30.0          # [Hz] position-loop bandwidth
    lag_s: 0.002                # [s] velocity-loop lag
    max_velocity: 3.0           # [rad/s]
    max_acceleration: 40.0      # [rad/s^2]
    encoder_resolution: 4.79e-5 # [rad] per count (2 pi / 2^17: a 17-bit encoder)
    noise_stddev: 2.0e-5        # [rad] measurement noise
    seed: 7
  initial_position: [0, 0]      # [rad] where the head is at activation
  faults: []                    # e.g. - {type: joint_stuck, at_cycle: 2000, axis: 1}

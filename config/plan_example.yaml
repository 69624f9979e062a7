# rotrax job file: planning section, documented like a schema.
# `rotrax check config/plan_example.yaml` prints its peaks and margins;
# `rotrax plan config/plan_example.yaml --out setpoints.csv` writes the setpoints.
# Units: radians, seconds (degrees only where a key says so). Quaternions are w, x, y, z (Hamilton).
# Unknown keys are errors (with a "did you mean" for typos); NaN/inf are refused.

trajectory:
  # Spline through the waypoints:
  #   bezier  Shoemake's quaternion Bezier (omega continuous at waypoints)  [default]
  #   slerp   piecewise slerp (omega jumps at waypoints)
  method: bezier

  # Bezier end control points a_0, b_N (bezier only):
  #   lecture  a_0 = Slerp(q_0, Slerp(q_2, q_1, 2), 1/3), b_N likewise: the reference
  #            construction; the curve starts and ends moving (a drive jumps at the start and
  #            stops abruptly at the end)  [default]
  #   rest     a_0 = q_0, b_N = q_N: angular velocity exactly 0 at the start and at the end
  #            (interior waypoints unchanged)
  ends: lecture

  # Control rate of the setpoints [Hz], > 0. Ticks are t_k = k / rate_hz; the last lands exactly
  # on the final waypoint.  [default 1000]
  rate_hz: 1000

  # Convention of the Euler setpoints (e1, e2, e3): any of the 24, scipy notation:
  # lowercase = static (extrinsic) axes, uppercase = rotating (intrinsic) axes, or spelled out
  # ("ZYX rotating", "extrinsic xyz").  [default ZYX]
  euler: ZYX

  # Optional limits on the orientation path (absent = no limit; a limit given must be within its
  # bound, README "Bounds": max_angular_velocity 0.001..100 rad/s, max_angular_acceleration
  # 0.001..100000 rad/s^2, so 0 is refused).
  limits:
    max_angular_velocity: 2.0        # [rad/s]
    max_angular_acceleration: 8.0    # [rad/s^2] (slerp: point-to-point, rest at every waypoint)
    # When the waypoints have times and the curve breaks a limit:
    #   error    refuse, naming the segment and the peak  [default]
    #   stretch  slow the segments down until it complies
    enforce: error

  # Exactly one waypoint source:
  #   waypoints:       a list (below)
  #   waypoints_file:  CSV t,qw,qx,qy,qz (optional header line, '#' comments); path relative to this file
  #   waypoints_amc:   {file: x.amc, bone: root, every: 20, fps: 120, first: 0, count: 0}
  #                    CMU AMC motion (degrees, R = Rz Ry Rx): one bone's orientation every `every`
  #                    frames from 0-based frame `first`, at most `count` (0 = all), t = frame / fps
  # At least 2 waypoints. Times t [s]: on every waypoint (strictly increasing) or on none (then
  # derived from the limits). Each waypoint has exactly one of:
  #   quat:   [w, x, y, z]   (normalized; q and -q are the same orientation; zero is refused)
  #   euler:  {seq: xyz, angles: [a1, a2, a3], degrees: false}
  #   rotvec: [x, y, z]      (axis * angle [rad])
  # A repeated waypoint holds the orientation for its segment. Consecutive waypoints exactly
  # 180 degrees apart are refused (the path between them is ambiguous).
  waypoints:
    - {t: 0.0, quat: [1, 0, 0, 0]}
    - {t: 1.5, euler: {seq: xyz, angles: [10, 20, 30], degrees: true}}
    - {t: 3.0, rotvec: [0, 0, 1.2]}
    - {t: 4.0, rotvec: [0, 0, 1.2]}     # hold for 1 s
    - {t: 6.0, euler: {seq: ZYX, angles: [0.3, -0.4, 0.0]}}

# Optional: how the orientation becomes joint angles. The joints are a chain of rotating axes
# (an intrinsic Euler decomposition R = R_axis1(j1) R_axis2(j2) [R_axis3(j3)]); 2 joints (pan-tilt)
# drop the rotation about the remaining axis (`rotrax check` reports it). Consecutive axes differ.
# Joint velocities are feed-forward from omega; near gimbal lock they are damped and flagged.
# A plan that would leave a joint's limits is refused before anything runs.
mount:
  joints:
    # name: unique, no commas or spaces (CSV columns NAME_pos, NAME_vel)
    # axis: x | y | z
    # min, max: joint-space limits [rad] (after sign and offset)  [default unlimited]
    # max_velocity: [rad/s], > 0  [default unlimited]
    # max_acceleration: [rad/s^2], in [1e-3, 1e5]  [default unlimited]
    #   (bezier with derived times or enforce: stretch slows the path where a joint would pass
    #   either limit, e.g. a pan-tilt near the zenith; see README "Mount joints")
    # sign: 1 or -1, offset [rad]: joint = sign * angle + offset  [defaults 1, 0]
    - {name: pan,  axis: z, min: -3.0, max: 3.0, max_velocity: 4.0}
    - {name: tilt, axis: y, min: -1.2, max: 1.2, max_velocity: 4.0, sign: -1, offset: 0.0}

# backend: absent = the simulated backend (sim). See config/gimbal_pan_tilt.yaml for backends and
# the controller section.

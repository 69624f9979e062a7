# The job of the vcan integration test (tests/can/vm_can_suite.sh): two CiA 402 drives (nodes 3
# and 4) following a 2 s pan-tilt plan at 1 kHz over real SocketCAN. Under software emulation the
# loop overruns now and then and stalls for tens of ms, so the tolerances that would stop the run
# on timing are off or generous.
trajectory:
  method: bezier
  rate_hz: 1000
  euler: ZYX
  waypoints:
    - {t: 0.0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}
    - {t: 1.0, euler: {seq: ZYX, angles: [20, -10, 0], degrees: true}}
    - {t: 2.0, euler: {seq: ZYX, angles: [-10, 5, 0], degrees: true}}

mount:
  joints:
    - {name: pan, axis: z, min: -2.9, max: 2.9}
    - {name: tilt, axis: y, min: -1.5, max: 1.5}

controller:
  path_tolerance: 0
  goal_tolerance: 0.05
  goal_time: 1.0
  watchdog_cycles: 200

backend:
  type: can
  stream: joints
  interface: vcan0
  heartbeat_period_s: 0.05
  heartbeat_timeout_s: 2.0
  sdo_timeout_s: 1.0
  joints:
    - {name: pan, node: 3, counts_per_rev: 4096, gear_ratio: 2.0, sign: 1, offset: 0.0, limits: [-2.9, 2.9]}
    - {name: tilt, node: 4, counts_per_rev: 8192, gear_ratio: 1.0, sign: -1, offset: 0.1}

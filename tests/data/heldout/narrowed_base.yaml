cara: 1
name: UR5 with a narrowed base joint pointing away from the operator
cell:
  floor: [[-1.5, -2.0], [2.0, -2.0], [2.0, 2.0], [-1.5, 2.0]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.8]}
    joint_limits:
      shoulder_pan_joint: [60, 120]
      shoulder_lift_joint: [-150, -30]
    tool:
      capsule: {length: 0.15, radius: 0.03}
      edges: blunt
      mass: 1.0
    payload: 0.5
    tcp_speed: 0.8
    stopping: {time: 0.35, distance: 0.25}
objects:
  - id: bench
    kind: table
    box: {size: [1.0, 1.0, 0.8], xyz: [0.0, 0.0, 0.4]}
human_access:
  areas:
    - id: operator
      polygon: [[-0.6, -1.9], [0.6, -1.9], [0.6, -1.2], [-0.6, -1.2]]
      activity: watching
      exposure: {per_hour: 10, duration_s: 60}

cara: 1
name: UR5 hanging from a gantry beam
cell:
  floor: [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
  height: 3.0
robots:
  - id: ur5_ceiling
    model: ur5
    base: {xyz: [0.0, 0.0, 2.0], rpy: [180, 0, 0]}
    tool:
      capsule: {length: 0.15, radius: 0.03}
      edges: edged
      mass: 0.8
    payload: 1.0
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - id: gantry_beam
    kind: machine
    box: {size: [4.0, 0.2, 0.2], xyz: [0.0, 0.0, 2.1]}
  - id: work_table
    kind: table
    box: {size: [1.0, 1.0, 0.9], xyz: [0.0, 0.0, 0.45]}
human_access:
  areas:
    - id: loading
      polygon: [[-1.0, -1.9], [1.0, -1.9], [1.0, -0.6], [-1.0, -0.6]]
      activity: loading the table under the robot
      exposure: {per_hour: 20, duration_s: 30}

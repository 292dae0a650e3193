cara: 1
name: UR5 behind a 1.4 m fence with 120 mm openings and a gap to the floor
cell:
  floor: [[-1.5, -2.0], [2.0, -2.0], [2.0, 2.0], [-1.5, 2.0]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.8]}
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - id: bench
    kind: table
    box: {size: [1.0, 1.0, 0.8], xyz: [0.0, 0.0, 0.4]}
  - id: front_fence
    kind: fence
    box: {size: [3.5, 0.05, 1.2], xyz: [0.25, -0.9, 0.8]}
    openings: {size: 0.12, shape: square}
human_access:
  areas:
    - id: front
      polygon: [[-1.0, -1.9], [1.5, -1.9], [1.5, -0.95], [-1.0, -0.95]]
      activity: passing by the fence
      exposure: {per_hour: 50, duration_s: 5}

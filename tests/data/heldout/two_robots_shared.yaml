cara: 1
name: Two UR5s sharing one operator area
cell:
  floor: [[-1.5, -1.5], [3.0, -1.5], [3.0, 1.5], [-1.5, 1.5]]
robots:
  - id: left
    model: ur5
    base: {xyz: [0.0, 0.0, 0.8]}
    tool: {capsule: {length: 0.15, radius: 0.03}, edges: blunt, mass: 1.0}
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
  - id: right
    model: ur5
    base: {xyz: [1.5, 0.0, 0.8], rpy: [0, 0, 180]}
    tool: {capsule: {length: 0.15, radius: 0.03}, edges: blunt, mass: 1.0}
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - id: long_bench
    kind: table
    box: {size: [2.4, 0.8, 0.8], xyz: [0.75, 0.0, 0.4]}
human_access:
  areas:
    - id: shared_station
      polygon: [[0.25, -1.4], [1.25, -1.4], [1.25, -0.45], [0.25, -0.45]]
      activity: loading parts for both robots
      exposure: {per_hour: 30, duration_s: 20}
      persons: 2

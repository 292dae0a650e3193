cara: 1
name: Fetch at a narrow high workbench
cell:
  floor: [[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]]
robots:
  - id: fetch
    model: fetch
    base: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 30]}
    payload: 0.5
    tcp_speed: 0.6
    stopping: {time: 0.4, distance: 0.2}
objects:
  - {id: high_bench, kind: table, box: {size: [0.4, 1.6, 1.0], xyz: [0.9, 0.3, 0.5], rpy: [0, 0, 30]}}
  - {id: bin, kind: fixture, box: {size: [0.3, 0.3, 0.15], xyz: [0.85, 0.25, 1.075]}}
human_access:
  areas:
    - id: across
      polygon: [[1.3, -0.5], [2.4, -0.5], [2.4, 1.4], [1.3, 1.4]]
      activity: taking kits off the bench
      exposure: {per_hour: 20, duration_s: 30}

cara: 1
name: Panda between a low table and a high shelf
cell:
  floor: [[-1.5, -1.5], [1.5, -1.5], [1.5, 1.5], [-1.5, 1.5]]
robots:
  - id: panda
    model: panda
    base: {xyz: [0.0, 0.0, 0.75]}
    tool: {box: {size: [0.06, 0.2, 0.1]}, edges: edged, mass: 0.7}
    payload: 0.5
    tcp_speed: 0.4
    stopping: {time: 0.3, distance: 0.1}
objects:
  - {id: robot_table, kind: table, box: {size: [0.6, 0.6, 0.75], xyz: [0.0, 0.0, 0.375]}}
  - {id: low_table, kind: table, box: {size: [0.6, 0.8, 0.6], xyz: [0.65, 0.0, 0.3]}}
  - {id: high_shelf, kind: table, box: {size: [0.4, 0.8, 1.1], xyz: [-0.55, 0.0, 0.55]}}
human_access:
  areas:
    - id: front
      polygon: [[-0.5, -1.4], [0.9, -1.4], [0.9, -0.5], [-0.5, -0.5]]
      activity: handing over parts to the robot (collaborative)
      exposure: {per_hour: 120, duration_s: 15}

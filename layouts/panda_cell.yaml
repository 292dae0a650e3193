cara: 1
name: Panda assembly table
# A Franka Panda (reach 0.855 m) bolted onto an assembly table whose top is at 0.85 m.
cell:
  floor: [[-1.0, -1.5], [2.0, -1.5], [2.0, 1.5], [-1.0, 1.5]]
robots:
  - id: panda
    model: panda
    base: {xyz: [0.0, 0.0, 0.85], rpy: [0, 0, 0]}
    tool:
      box: {size: [0.06, 0.2, 0.1]}   # parallel gripper envelope
      edges: edged
      mass: 0.7
    payload: 0.3
    tcp_speed: 0.5
    stopping: {time: 0.3, distance: 0.12}
objects:
  - id: assembly_table
    kind: table
    box: {size: [1.4, 1.0, 0.85], xyz: [0.5, 0.0, 0.425]}
  - id: press_fixture
    kind: fixture
    box: {size: [0.25, 0.2, 0.12], xyz: [0.55, -0.25, 0.91]}
  - id: parts_rack
    kind: machine
    box: {size: [0.5, 0.4, 1.5], xyz: [-0.6, 0.9, 0.75]}
human_access:
  areas:
    - id: assembly_station
      polygon: [[0.2, -1.4], [1.2, -1.4], [1.2, -0.55], [0.2, -0.55]]
      activity: joining parts next to the robot (collaborative)
      exposure: {per_hour: 60, duration_s: 40}
      persons: 1
tasks:
  - id: insert_pins
    robot: panda
    region: {box: {size: [0.4, 0.5, 0.25], xyz: [0.5, 0.0, 1.0]}}
safety_devices: []
assessment:
  resolution: 0.02
  method: iso13849

cara: 1
name: Large hall, 20 m x 20 m, one UR10 in a corner
cell:
  floor: [[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]
robots:
  - id: ur10
    model: ur10
    base: {xyz: [2.0, 2.0, 0.5]}
    payload: 5.0
    tcp_speed: 1.0
    stopping: {time: 0.5, distance: 0.4}
objects:
  - {id: pedestal, kind: box, box: {size: [0.4, 0.4, 0.5], xyz: [2.0, 2.0, 0.25]}}
  - {id: rack, kind: machine, box: {size: [2.0, 0.6, 2.0], xyz: [15.0, 15.0, 1.0]}}
human_access:
  areas:
    - id: robot_side
      polygon: [[0.5, 3.5], [4.0, 3.5], [4.0, 5.0], [0.5, 5.0]]
      activity: palletising supervision
      exposure: {per_hour: 4, duration_s: 60}
    - id: far_corner
      polygon: [[17.0, 17.0], [19.5, 17.0], [19.5, 19.5], [17.0, 19.5]]
      activity: office corner far from the robot
      exposure: {per_hour: 60, duration_s: 3600}

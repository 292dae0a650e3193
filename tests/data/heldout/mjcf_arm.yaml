cara: 1
name: Small MJCF arm on a pedestal
cell:
  floor: [[-1.2, -1.2], [1.2, -1.2], [1.2, 1.2], [-1.2, 1.2]]
robots:
  - id: mj_arm
    mjcf: models/mj_arm.xml
    base: {xyz: [0.0, 0.0, 0.9]}
    payload: 0.1
    tcp_speed: 0.5
    stopping: {time: 0.25, distance: 0.1}
objects:
  - id: pedestal
    kind: box
    box: {size: [0.3, 0.3, 0.9], xyz: [0.0, 0.0, 0.45]}
  - id: tray
    kind: table
    box: {size: [0.5, 0.5, 0.7], xyz: [0.55, 0.0, 0.35]}
human_access:
  areas:
    - id: side
      polygon: [[-0.5, -1.1], [0.5, -1.1], [0.5, -0.4], [-0.5, -0.4]]
      activity: removing trays
      exposure: {per_hour: 6, duration_s: 30}

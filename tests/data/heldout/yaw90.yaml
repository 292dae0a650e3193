cara: 1
name: UR10 turned 90 degrees on a pedestal
cell:
  floor: [[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]]
robots:
  - id: ur10
    model: ur10
    base: {xyz: [0.0, 0.0, 0.6], rpy: [0, 0, 90]}
    joint_limits:
      shoulder_pan_joint: [-60, 60]
    tool:
      capsule: {length: 0.2, radius: 0.04}
      edges: blunt
      mass: 1.5
    payload: 4.0
    tcp_speed: 1.2
    stopping: {time: 0.5, distance: 0.4}
objects:
  - id: pedestal
    kind: box
    box: {size: [0.4, 0.4, 0.6], xyz: [0.0, 0.0, 0.3]}
  - id: conveyor
    kind: machine
    box: {size: [3.0, 0.5, 0.8], xyz: [0.0, 1.0, 0.4]}
human_access:
  areas:
    # the pan axis is limited to +-60 deg about the rotated base x axis, i.e. towards +y
    # (the conveyor); the operator stands behind, at -y
    - id: rear
      polygon: [[-1.0, -1.9], [1.0, -1.9], [1.0, -1.5], [-1.0, -1.5]]
      activity: inspecting
      exposure: {per_hour: 4, duration_s: 60}

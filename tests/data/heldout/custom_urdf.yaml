cara: 1
name: Custom 4-axis arm (URDF with package:// STL meshes)
cell:
  floor: [[-1.5, -1.5], [1.5, -1.5], [1.5, 1.5], [-1.5, 1.5]]
robots:
  - id: qa_arm
    urdf: models/qa_arm/qa_arm.urdf
    package_dirs: [models]
    base: {xyz: [0.0, 0.0, 0.75]}
    tool:
      sphere: {radius: 0.04}
      edges: blunt
      mass: 0.3
    payload: 0.2
    tcp_speed: 0.8
    stopping: {time: 0.3, distance: 0.15}
objects:
  - id: stand
    kind: table
    box: {size: [0.8, 0.8, 0.75], xyz: [0.0, 0.0, 0.375]}
  - id: press
    kind: machine
    mesh: {file: meshes/press.stl, xyz: [0.65, 0.0, 0.0]}
human_access:
  areas:
    - id: front
      polygon: [[-0.6, -1.4], [0.6, -1.4], [0.6, -0.5], [-0.6, -0.5]]
      activity: feeding blanks
      exposure: {per_hour: 40, duration_s: 10}

cara: 1
name: UR5 screw-driving workbench, second fixture at the operator edge
cell:
  floor: [[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]]   # floor polygon of the cell
robots:
  - id: ur5
    model: ur5                 # a built-in model id (see `cara robots`), or instead:
    # urdf: models/arm.urdf    # a URDF file
    # mjcf: models/arm.xml     # an MJCF file
    # package_dirs: [models]   # roots for package:// mesh URIs
    base: {xyz: [0.0, 0.0, 0.80], rpy: [0, 0, 0]}
    joint_limits:              # optional software (safety-rated) axis limits, degrees / metres
      shoulder_pan_joint: [-120, 120]
    tool:                      # optional end-effector geometry, attached at the flange
      capsule: {length: 0.18, radius: 0.03}
      edges: blunt             # blunt | edged | pointed
      mass: 1.2
    payload: 0.5               # kg, workpiece
    tcp_speed: 1.0             # m/s, highest programmed TCP speed
    stopping: {time: 0.35, distance: 0.25}   # worst-case stop (category 1), from the datasheet
objects:                        # fixed rigid objects
  - id: workbench
    kind: table                # table | fixture | machine | wall | fence | box
    box: {size: [1.2, 0.8, 0.8], xyz: [0.6, 0.0, 0.4]}    # xyz = box centre; optional rpy
  - id: jig
    kind: fixture
    mesh: {file: meshes/jig.stl, xyz: [0.6, 0.2, 0.8], scale: 1.0}
  - id: clamp_block
    kind: fixture
    box: {size: [0.3, 0.15, 0.25], xyz: [0.6, -0.3, 0.925]}
  - id: back_fence
    kind: fence                # a fence blocks access; people can reach over it by ISO 13857
    box: {size: [0.05, 3.0, 1.4], xyz: [2.0, 0.0, 0.7]}
human_access:
  areas:                       # floor polygons where people stand or walk
    - id: operator_station
      polygon: [[0.0, -1.4], [1.2, -1.4], [1.2, -0.4], [0.0, -0.4]]
      activity: loading parts
      exposure: {per_hour: 30, duration_s: 20}   # how often, and how long each time
      persons: 1
tasks:                          # point-to-point robot tasks; goals are drawn from the region
  - id: screw_driving
    robot: ur5
    region: {box: {size: [0.6, 0.5, 0.3], xyz: [0.6, 0.0, 0.95]}}
safety_devices: []              # measures already installed (scanner, light curtain, ...)
assessment:
  resolution: 0.02             # voxel edge in metres
  method: iso13849             # risk-estimation scheme; others may be added (iec62061, hrn)

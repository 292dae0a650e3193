cara: 1
name: Three-robot line (UR5, Panda, UR10) - benchmark cell
# Three robots share one cell: a UR5 screw-driving bench, a Panda assembly table and a UR10
# palletising from a pedestal. Used by benchmarks/ as the multi-robot workload.
cell:
  floor: [[-2.0, -2.0], [5.0, -2.0], [5.0, 2.5], [-2.0, 2.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.8]}
    joint_limits:
      shoulder_pan_joint: [-150, 150]
    tool:
      capsule: {length: 0.18, radius: 0.03}
      edges: blunt
      mass: 1.2
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
  - id: panda
    model: panda
    base: {xyz: [2.0, 0.0, 0.85]}
    tool:
      box: {size: [0.06, 0.2, 0.1]}
      edges: edged
      mass: 0.7
    payload: 0.3
    tcp_speed: 0.5
    stopping: {time: 0.3, distance: 0.12}
  - id: ur10
    model: ur10
    base: {xyz: [4.0, 0.5, 0.6], rpy: [0, 0, 180]}
    tool:
      sphere: {radius: 0.08}   # vacuum gripper head
      edges: blunt
      mass: 2.0
    payload: 5.0
    tcp_speed: 1.5
    stopping: {time: 0.5, distance: 0.45}
objects:
  - id: ur5_bench
    kind: table
    box: {size: [1.2, 0.8, 0.8], xyz: [0.6, 0.0, 0.4]}
  - id: jig
    kind: fixture
    mesh: {file: meshes/jig.stl, xyz: [0.6, 0.2, 0.8], scale: 1.0}
  - id: panda_table
    kind: table
    box: {size: [1.0, 0.8, 0.85], xyz: [2.4, 0.0, 0.425]}
  - id: press_fixture
    kind: fixture
    box: {size: [0.25, 0.2, 0.12], xyz: [2.5, -0.2, 0.91]}
  - id: ur10_pedestal
    kind: box
    box: {size: [0.4, 0.4, 0.6], xyz: [4.0, 0.5, 0.3]}
  - id: pallet
    kind: box
    box: {size: [1.2, 0.8, 0.15], xyz: [3.7, -0.2, 0.075]}
  - id: rear_fence
    kind: fence
    box: {size: [7.0, 0.05, 1.4], xyz: [1.5, 2.4, 0.7]}
    openings: {size: 0.04, shape: square}
human_access:
  areas:
    - id: ur5_station
      polygon: [[0.0, -1.4], [1.2, -1.4], [1.2, -0.45], [0.0, -0.45]]
      activity: loading parts for screw driving
      exposure: {per_hour: 30, duration_s: 20}
      persons: 1
    - id: panda_station
      polygon: [[1.9, -1.4], [2.9, -1.4], [2.9, -0.45], [1.9, -0.45]]
      activity: collaborative assembly
      exposure: {per_hour: 60, duration_s: 40}
      persons: 1
    - id: pallet_exchange
      polygon: [[3.0, -1.9], [4.9, -1.9], [4.9, -0.8], [3.0, -0.8]]
      activity: exchanging full pallets
      exposure: {per_hour: 2, duration_s: 120}
      persons: 1
tasks:
  - id: screw_driving
    robot: ur5
    region: {box: {size: [0.6, 0.5, 0.3], xyz: [0.6, 0.0, 0.95]}}
  - id: insert_pins
    robot: panda
    region: {box: {size: [0.4, 0.5, 0.25], xyz: [2.5, 0.0, 1.0]}}
  - id: palletise
    robot: ur10
    region: {box: {size: [0.6, 0.5, 0.4], xyz: [3.8, -0.2, 0.45]}}
safety_devices:
  - id: pallet_scanner
    kind: laser_scanner
    robots: [ur10]
    response_time: 0.08
    detection_capability: 0.07
    approach: parallel
    height: 0.3
    field: [[3.0, -1.9], [4.9, -1.9], [4.9, -0.8], [3.0, -0.8]]
    performance_level: d
    stop_category: 1
  - id: rear_fence_guard
    kind: fence
    object: rear_fence
assessment:
  resolution: 0.02
  method: iso13849
  iso13855_edition: "2010"

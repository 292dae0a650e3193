cara: 1
name: UR5 bench with a laser scanner, ISO 13855:2024
cell:
  floor: [[-1.5, -2.0], [2.5, -2.0], [2.5, 1.5], [-1.5, 1.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.8]}
    tool: {capsule: {length: 0.18, radius: 0.03}, edges: blunt, mass: 1.2}
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - {id: workbench, kind: table, box: {size: [1.2, 0.8, 0.8], xyz: [0.6, 0.0, 0.4]}}
human_access:
  areas:
    - id: operator_station
      polygon: [[0.0, -1.9], [1.2, -1.9], [1.2, -0.4], [0.0, -0.4]]
      activity: loading parts
      exposure: {per_hour: 30, duration_s: 20}
safety_devices:
  - id: front_scanner
    kind: laser_scanner
    response_time: 0.08
    detection_capability: 0.07
    approach: parallel
    height: 0.3
    field: [[-0.5, -1.9], [1.7, -1.9], [1.7, -0.45], [-0.5, -0.45]]
    performance_level: d
    stop_category: 1
assessment:
  method: iso13849
  iso13855_edition: 2024

cara: 1
name: Fetch mobile manipulator at a kitting table
# Fetch is a mobile manipulator: its base stands on the floor (z = 0) and its torso lifts the
# arm; the built-in model includes the torso joint. The arm reaches about 1.1 m from the
# shoulder, so the table is placed within 0.4 to 0.9 m of the base.
cell:
  floor: [[-1.5, -2.0], [3.0, -2.0], [3.0, 2.0], [-1.5, 2.0]]
robots:
  - id: fetch
    model: fetch
    base: {xyz: [0.0, 0.0, 0.0], rpy: [0, 0, 0]}
    payload: 1.0               # kg, a small part bin
    tcp_speed: 0.8             # m/s
    stopping: {time: 0.4, distance: 0.2}
objects:
  - id: kitting_table
    kind: table
    box: {size: [0.6, 1.2, 0.75], xyz: [0.85, 0.0, 0.375]}
  - id: part_fixture
    kind: fixture
    box: {size: [0.2, 0.3, 0.08], xyz: [0.75, 0.3, 0.79]}
  - id: side_wall
    kind: wall
    box: {size: [4.5, 0.1, 2.2], xyz: [0.75, 1.95, 1.1]}
human_access:
  areas:
    - id: kitting_station
      polygon: [[1.25, -1.0], [2.2, -1.0], [2.2, 1.0], [1.25, 1.0]]
      activity: filling kits across the table
      exposure: {per_hour: 12, duration_s: 60}
      persons: 1
    - id: aisle
      polygon: [[-1.4, -1.9], [2.9, -1.9], [2.9, -1.3], [-1.4, -1.3]]
      activity: walking past
      exposure: {per_hour: 20, duration_s: 5}
      persons: 2
tasks:
  - id: pick_to_kit
    robot: fetch
    region: {box: {size: [0.4, 0.8, 0.25], xyz: [0.8, 0.0, 0.9]}}
safety_devices: []
assessment:
  resolution: 0.02
  method: iso13849

cara: 1
name: UR5 workbench, frequent access (safety chain fails PL e)
document:
  title: Risk assessment and safety-function verification, screw-driving cell 3
  cell_id: CELL-03
  machine:
    manufacturer: Example Automation Ltd
    type: UR5 screw-driving workbench
    serial_number: EA-2026-0042
    year: "2026"
    location: Hall 2, line 4
    intended_use: >-
      Screw-driving of housings on the jig; one trained operator loads and unloads parts at
      the operator station a few times per hour. Not for use by untrained persons.
  revision: C
  author: A. Engineer
  date: "2026-12-18"
  approvals:
    - {role: prepared, name: A. Engineer}
    - {role: checked}
    - {role: approved}
  revisions:
    - {revision: A, date: "2026-11-02", author: A. Engineer, text: "first assessment, no scanner"}
  phases:
    - operation
    - {phase: setting, note: teaching with the enabling device at reduced speed}
    - cleaning
    - {phase: maintenance, areas: [right_side], note: "jig changeover from the right side, robot stopped"}
  information_for_use:
    - Check the scanner's protective field after every change to the cell (validation plan).
cell:
  floor: [[-1.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-1.5, 1.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.80], rpy: [0, 0, 0]}
    joint_limits:
      shoulder_pan_joint: [-120, 120]
    tool:
      capsule: {length: 0.18, radius: 0.03}
      edges: blunt
      mass: 1.2
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - id: workbench
    kind: table
    box: {size: [1.2, 0.8, 0.8], xyz: [0.6, 0.0, 0.4]}
  - id: jig
    kind: fixture
    mesh: {file: meshes/jig.stl, xyz: [0.6, 0.2, 0.8], scale: 1.0}
  - id: back_fence
    kind: fence
    box: {size: [0.05, 3.0, 1.4], xyz: [2.0, 0.0, 0.7]}
human_access:
  areas:                       # together they cover the whole accessible floor
    - id: operator_station
      polygon: [[-1.5, -1.5], [2.5, -1.5], [2.5, -0.4], [-1.5, -0.4]]
      activity: loading parts
      exposure: {per_hour: 30, duration_s: 20}   # 30 entries/h: F2, the PLr rises to e
      persons: 1
    - id: rear_aisle
      polygon: [[-1.5, 0.4], [2.5, 0.4], [2.5, 1.5], [-1.5, 1.5]]
      activity: passing by (material supply)
      exposure: {per_hour: 0.5, duration_s: 30}
      persons: 1
    - id: left_side
      polygon: [[-1.5, -0.4], [0.0, -0.4], [0.0, 0.4], [-1.5, 0.4]]
      activity: passing by
      exposure: {per_hour: 0.5, duration_s: 30}
      persons: 1
    - id: right_side
      polygon: [[1.2, -0.4], [2.5, -0.4], [2.5, 0.4], [1.2, 0.4]]
      activity: maintenance access to the jig
      exposure: {per_hour: 0.25, duration_s: 60}
      persons: 1
tasks:
  - id: screw_driving
    robot: ur5
    region: {box: {size: [0.6, 0.5, 0.3], xyz: [0.6, 0.0, 0.95]}}
safety_devices:
  - id: scanner
    kind: laser_scanner
    pose: {xyz: [1.3, -1.45, 0.3], rpy: [0, 0, 90]}
    height: 0.3
    response_time: 0.08
    detection_capability: 0.07
    approach: parallel
    stop_category: 1
    safety: {builtin: type3_laser_scanner}
safety_functions:
  - id: sf_scanner_stop
    title: Protective stop of the UR5 when a person enters the scanner's protective field
    implements: [ssm]
    plr: d          # stated: the scanner stop guards the operator station at every exposure
    subsystems:
      - {role: sensor, device: scanner}
      - {role: logic, name: Pilz PNOZ s4.1 safety relay, builtin: pilz_pnoz_s4_1}
      - {role: robot, robot: ur5, function: "safeguard stop input (protective stop, category 1)"}
  - id: sf_speed_limit
    title: Safety-rated reduced speed (TCP speed limit) of the UR5
    implements: [reduced_speed]
    subsystems:
      - {role: robot, robot: ur5, function: TCP speed limit}
  - id: sf_axis_limit
    title: Safety-rated soft axis limit of the UR5 base joint
    implements: [axis_limits]
    subsystems:
      - {role: robot, robot: ur5, function: joint position limit}
assessment:
  resolution: 0.02
  method: iso13849

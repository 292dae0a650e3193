cara: 1
name: UR5 workbench, operator area moved 3 m away
cell:
  floor: [[-1.5, -1.5], [6.0, -1.5], [6.0, 1.5], [-1.5, 1.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.80]}
    tool: {capsule: {length: 0.18, radius: 0.03}, edges: blunt, mass: 1.2}
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - {id: workbench, kind: table, box: {size: [1.2, 0.8, 0.8], xyz: [0.6, 0.0, 0.4]}}
  # 2.8 m fences (above the 2.7 m upward reach) enclose the robot: every floor people can walk
  # onto is accessible, so without them the open floor next to the bench would be hazardous
  - {id: fence_n, kind: fence, box: {size: [4.4, 0.05, 2.8], xyz: [0.825, 1.35, 1.4]}}
  - {id: fence_s, kind: fence, box: {size: [4.4, 0.05, 2.8], xyz: [0.825, -1.35, 1.4]}}
  - {id: fence_w, kind: fence, box: {size: [0.05, 2.75, 2.8], xyz: [-1.35, 0.0, 1.4]}}
  - {id: fence_e, kind: fence, box: {size: [0.05, 2.75, 2.8], xyz: [3.0, 0.0, 1.4]}}
human_access:
  areas:
    - id: far_station
      polygon: [[4.0, -1.0], [5.5, -1.0], [5.5, 1.0], [4.0, 1.0]]
      activity: packing at a distant table
      exposure: {per_hour: 30, duration_s: 600}

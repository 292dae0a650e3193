cara: 1
name: "<script>alert(1)</script> \"><img src=x onerror=alert(1)> & </td></table>"
cell:
  floor: [[-1.5, -1.5], [2.0, -1.5], [2.0, 1.5], [-1.5, 1.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.8]}
    tool: {capsule: {length: 0.15, radius: 0.03}, edges: blunt, mass: 1.0}
    payload: 0.5
    tcp_speed: 1.0
    stopping: {time: 0.35, distance: 0.25}
objects:
  - {id: bench, kind: table, box: {size: [1.0, 0.8, 0.8], xyz: [0.4, 0.0, 0.4]}}
human_access:
  areas:
    - id: op
      polygon: [[0.0, -1.4], [1.0, -1.4], [1.0, -0.45], [0.0, -0.45]]
      activity: "<script>alert(1)</script>\"><img src=x onerror=alert(1)><!-- ]]> {{x}} ${x}"
      exposure: {per_hour: 30, duration_s: 20}
  population:
    source: "<img src=x onerror=alert(2)> population </style><script>alert(3)</script>"

cara: 1
name: UR5 bench without declared access areas
# No human_access block: the accessible floor is the cell floor minus objects. No stopping,
# tcp_speed or payload either: the built-in worst-case defaults apply (the report must say so).
cell:
  floor: [[-1.5, -1.5], [2.0, -1.5], [2.0, 1.5], [-1.5, 1.5]]
robots:
  - id: ur5
    model: ur5
    base: {xyz: [0.0, 0.0, 0.80]}
objects:
  - id: bench
    kind: table
    box: {size: [1.2, 0.8, 0.8], xyz: [0.4, 0.0, 0.4]}
  - id: rear_wall
    kind: wall
    box: {size: [0.1, 3.0, 2.5], xyz: [-1.45, 0.0, 1.25]}

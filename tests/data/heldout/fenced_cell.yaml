cara: 1
name: UR10 behind a closed 2.8 m fence, mesh fence with openings at the side
cell:
  floor: [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
robots:
  - id: ur10
    model: ur10
    base: {xyz: [0.0, 0.0, 0.0]}
    payload: 5.0
    tcp_speed: 1.5
    stopping: {time: 0.5, distance: 0.45}
objects:
  # a closed square of 2.8 m fences around the robot (1.6 m inner half-width)
  - {id: fence_south, kind: fence, box: {size: [3.3, 0.05, 2.8], xyz: [0.0, -1.625, 1.4]}}
  - {id: fence_north, kind: fence, box: {size: [3.3, 0.05, 2.8], xyz: [0.0, 1.625, 1.4]}}
  - {id: fence_west, kind: fence, box: {size: [0.05, 3.3, 2.8], xyz: [-1.625, 0.0, 1.4]}}
  - {id: fence_east, kind: fence, box: {size: [0.05, 3.3, 2.8], xyz: [1.625, 0.0, 1.4]},
     openings: {size: 0.03, shape: square}}
human_access:
  areas:
    - id: outside_south
      polygon: [[-2.0, -2.9], [2.0, -2.9], [2.0, -1.7], [-2.0, -1.7]]
      activity: walking along the fence
      exposure: {per_hour: 30, duration_s: 10}
    - id: outside_east
      polygon: [[1.7, -1.5], [2.9, -1.5], [2.9, 1.5], [1.7, 1.5]]
      activity: reading the HMI at the mesh fence
      exposure: {per_hour: 10, duration_s: 60}

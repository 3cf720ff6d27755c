version: 1
description: two lanes
lanes:
  - {id: 1,!centerline: [[0, 0], [10, 0]], width_m: 3.5, successors: [2]}
  - id: 2
    centerline: [[20, 5], [30, 5]]
    width_m: 3.0
    speed_limit_mps: 8.0
    predecessors: [0]
    is_intersection: true

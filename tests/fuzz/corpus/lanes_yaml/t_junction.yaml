# A hand-made T-junction in srq's YAML lane schema (data/lanes/README.md). Map frame [m], x east,
# y north, right-hand traffic, 3.5 m lanes. The main road runs along x (eastbound lanes centred on
# y = -1.75, westbound on y = +1.75); the side road leaves the junction box |x|, |y| <= 3.5 to the
# north (northbound lanes on x = +1.75, southbound on x = -1.75).
#
#                    6 |   ^ 5
#                      v   |
#   11 <-------- 10 <---------- 9     westbound  (y = +1.75)
#   1 ---------> 2  ----------> 3     eastbound  (y = -1.75), ego on lane 1
#                                      turns: 4 (1 -> 5, left), 7 (6 -> 3, left),
#                                             8 (6 -> 11, right), 12 (9 -> 5, right)
# Made by hand for srq's tests and demo (Apache-2.0, like srq's code).
version: 1
description: "T-junction, 3.5 m lanes, side road to the north"
lanes:
  - id: 1  # eastbound approach (ego)
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: false
    successors: [2, 4]
    centerline: [[-60.0, -1.75], [-3.5, -1.75]]
  - id: 2  # eastbound straight through the junction
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: true
    successors: [3]
    centerline: [[-3.5, -1.75], [3.5, -1.75]]
  - id: 3  # eastbound exit
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: false
    successors: []
    centerline: [[3.5, -1.75], [60.0, -1.75]]
  - id: 4  # eastbound left turn into the side road (r = 5.25 m)
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: true
    successors: [5]
    centerline: [[-3.5, -1.75], [-2.141, -1.571], [-0.875, -1.047], [0.212, -0.212], [1.047, 0.875], [1.571, 2.141], [1.75, 3.5]]
  - id: 5  # side road northbound exit
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: false
    successors: []
    centerline: [[1.75, 3.5], [1.75, 60.0]]
  - id: 6  # side road southbound approach
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: false
    successors: [7, 8]
    centerline: [[-1.75, 60.0], [-1.75, 3.5]]
  - id: 7  # side road left turn to eastbound (r = 5.25 m)
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: true
    successors: [3]
    centerline: [[-1.75, 3.5], [-1.571, 2.141], [-1.047, 0.875], [-0.212, -0.212], [0.875, -1.047], [2.141, -1.571], [3.5, -1.75]]
  - id: 8  # side road right turn to westbound (r = 1.75 m)
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: true
    successors: [11]
    centerline: [[-1.75, 3.5], [-1.984, 2.625], [-2.625, 1.984], [-3.5, 1.75]]
  - id: 9  # westbound approach (oncoming for the ego)
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: false
    successors: [10, 12]
    centerline: [[60.0, 1.75], [3.5, 1.75]]
  - id: 10  # westbound straight through the junction
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: true
    successors: [11]
    centerline: [[3.5, 1.75], [-3.5, 1.75]]
  - id: 11  # westbound exit
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: false
    successors: []
    centerline: [[-3.5, 1.75], [-60.0, 1.75]]
  - id: 12  # westbound right turn into the side road (r = 1.75 m)
    width_m: 3.5
    speed_limit_mps: 13.89
    is_intersection: true
    successors: [5]
    centerline: [[3.5, 1.75], [2.625, 1.984], [1.984, 2.625], [1.75, 3.5]]

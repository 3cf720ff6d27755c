# Stop-controlled approach: the ego must stop at the stop line, then creep into the intersection to
# see the cross road that the close corner buildings hide (the case driving stacks solve with fixed
# creep speeds and timeouts). Not in the paper. Format: eval/README.md.
name: s6_stop_line_creep
paper_scenario: 0
description: "Stop line before an intersection with close corner buildings; creep to see, cross traffic from the right"
time_limit_s: 40
ego:
  route: [1, 10, 2]
  start_s_m: 20
  start_speed_kph: 30
  goal_s_m: 113
  stop_line_s_m: 72          # [m] 8 m before the intersection centre (front of the ego stops here)
  stop_dwell_s: 1.0
lanes:
  # approaches and exits (right-hand traffic, 3.5 m lanes, intersection box |x|,|y| <= 7)
  - id: 1
    points: [[1.75, -80], [1.75, -7]]
    speed_limit_kph: 30
    successors: [10, 11, 12]
  - id: 2
    points: [[1.75, 7], [1.75, 80]]
    speed_limit_kph: 30
  - id: 3
    points: [[-1.75, 80], [-1.75, 7]]
    speed_limit_kph: 30
    successors: [15, 18, 21]
  - id: 4
    points: [[-1.75, -7], [-1.75, -80]]
    speed_limit_kph: 30
  - id: 5
    points: [[80, 1.75], [7, 1.75]]
    speed_limit_kph: 30
    successors: [14, 17, 20]
  - id: 6
    points: [[-7, 1.75], [-80, 1.75]]
    speed_limit_kph: 30
  - id: 7
    points: [[-80, -1.75], [-7, -1.75]]
    speed_limit_kph: 30
    successors: [13, 16, 19]
  - id: 8
    points: [[7, -1.75], [80, -1.75]]
    speed_limit_kph: 30
  # connectors inside the intersection
  - id: 10
    points: [[1.75, -7], [1.75, 7]]
    speed_limit_kph: 30
    successors: [2]
    intersection: true
  - id: 11
    arc: {center: [-7, -7], radius_m: 8.75, start_deg: 0, end_deg: 90}
    speed_limit_kph: 30
    successors: [6]
    intersection: true
  - id: 12
    arc: {center: [7, -7], radius_m: 5.25, start_deg: 180, end_deg: 90}
    speed_limit_kph: 30
    successors: [8]
    intersection: true
  - id: 13
    points: [[-7, -1.75], [7, -1.75]]
    speed_limit_kph: 30
    successors: [8]
    intersection: true
  - id: 14
    points: [[7, 1.75], [-7, 1.75]]
    speed_limit_kph: 30
    successors: [6]
    intersection: true
  - id: 15
    points: [[-1.75, 7], [-1.75, -7]]
    speed_limit_kph: 30
    successors: [4]
    intersection: true
  - id: 16
    arc: {center: [-7, 7], radius_m: 8.75, start_deg: -90, end_deg: 0}
    speed_limit_kph: 30
    successors: [2]
    intersection: true
  - id: 17
    arc: {center: [7, -7], radius_m: 8.75, start_deg: 90, end_deg: 180}
    speed_limit_kph: 30
    successors: [4]
    intersection: true
  - id: 18
    arc: {center: [7, 7], radius_m: 8.75, start_deg: 180, end_deg: 270}
    speed_limit_kph: 30
    successors: [8]
    intersection: true
  - id: 19
    arc: {center: [-7, -7], radius_m: 5.25, start_deg: 90, end_deg: 0}
    speed_limit_kph: 30
    successors: [4]
    intersection: true
  - id: 20
    arc: {center: [7, 7], radius_m: 5.25, start_deg: 270, end_deg: 180}
    speed_limit_kph: 30
    successors: [2]
    intersection: true
  - id: 21
    arc: {center: [-7, 7], radius_m: 5.25, start_deg: 0, end_deg: -90}
    speed_limit_kph: 30
    successors: [6]
    intersection: true
occluders:
  # corner buildings 5.5 m from the road axes (s3: 6.5 m): from the stop line the cross road is
  # in view only ~12 m to either side; the sensor must pass y = -5.5 to see along it
  - name: building_sw
    polygon: [[-60, -60], [-5.5, -60], [-5.5, -5.5], [-60, -5.5]]
    height_m: 12
  - name: building_se
    polygon: [[5.5, -60], [60, -60], [60, -5.5], [5.5, -5.5]]
    height_m: 12
  - name: building_ne
    polygon: [[5.5, 5.5], [60, 5.5], [60, 60], [5.5, 60]]
    height_m: 12
  - name: building_nw
    polygon: [[-60, 5.5], [-5.5, 5.5], [-5.5, 60], [-60, 60]]
    height_m: 12
occluded_agents:
  - name: cross_from_right
    type: vehicle
    lanes: [5, 14, 6]
    trigger_ego_s_m: 68.5    # [m] released as the ego comes to the line (timed at its creep)
    meet_offset_s: [-1.0, 1.0]

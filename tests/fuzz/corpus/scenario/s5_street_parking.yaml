# Street with parked vans on the right; a pedestrian steps out between two of them
# Modelled on the paper's Fig. 7 (5). Format: eval/README.md.
name: s5_street_parking
paper_scenario: 5
description: "Street with parked vans on the right; a pedestrian steps out between two of them"
time_limit_s: 40
ego:
  route: [1]
  start_s_m: 10
  start_speed_kph: 30
  goal_s_m: 110
lanes:
  - id: 1
    points: [[1.75, -60], [1.75, 80]]
    speed_limit_kph: 30
  - id: 2
    points: [[-1.75, 80], [-1.75, -60]]
    speed_limit_kph: 30
occluders:
  - name: parked_van_0
    box: {center: [4.5, -22], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_1
    box: {center: [4.5, -16.5], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_2
    box: {center: [4.5, -11], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_3
    box: {center: [4.5, -5.5], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_4
    box: {center: [4.5, 0], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_5
    box: {center: [4.5, 5.5], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_6
    box: {center: [4.5, 11], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_7
    box: {center: [4.5, 16.5], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_8
    box: {center: [4.5, 22], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_9
    box: {center: [4.5, 27.5], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: parked_van_10
    box: {center: [4.5, 33], yaw_deg: 90, length_m: 4.5, width_m: 1.8}
    height_m: 2.0
  - name: building_east
    polygon: [[9, -60], [20, -60], [20, 80], [9, 80]]
    height_m: 10
occluded_agents:
  - name: pedestrian
    type: pedestrian
    path: [[7.5, 8.25], [-4, 8.25]]
    trigger_ego_s_m: 35
    meet_offset_s: [-1.5, 1.5]

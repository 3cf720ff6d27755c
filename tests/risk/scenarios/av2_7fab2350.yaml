# srq risk scenario: the bundled Argoverse 2 log (data/av2_7fab2350, Pittsburgh), first sweep.
# Run: srq risk --scenario tests/risk/scenarios/av2_7fab2350.yaml --out /tmp/srq_risk_av2
version: 1
description: "AV2 7fab2350, sweep 315966265259836000, route through the intersection ahead"
config: ../../../services/config/srq.yaml
lane_map:
  file: ../../../data/av2_7fab2350/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json
  format: av2
route: [38114426, 38114349, 38114428, 38114332, 38109824]
ego:
  position_m: [5223.81375744, 2385.37305919]   # sweep_poses_city_SE3_egovehicle.csv, row 1
  yaw_rad: -0.5664                             # from its quaternion
  speed_mps: 5.0
visibility:
  clouds:
    - path: ../../../data/av2_7fab2350/315966265259836000.bin
      format: kitti                            # AV2 sweeps in the KITTI layout, egovehicle frame
      pose:
        xyz_m: [5223.81375744, 2385.37305919, 69.0697341039]
        quat_wxyz: [0.959913855389, -0.00744582713874, -0.0215228021716, -0.279368428561]
      sensor_origin_m: [1.35018, 0.0, 1.64042]  # up_lidar in the egovehicle frame

# srq recording manifest (README.md, "Recordings (srq process)"): the Argoverse 2 sensor log
# 7fab2350 in Pittsburgh, both lidar sweeps, referenced in place from data/av2_7fab2350/.
name: av2_7fab2350
clouds:
  format: kitti        # AV2 sweeps converted to the KITTI layout (float32 x, y, z, intensity)
  frame: ego           # points are in the egovehicle frame, not the lidar frame
  files:
    - {file: ../../av2_7fab2350/315966265259836000.bin, stamp_ns: 315966265259836000}
    - {file: ../../av2_7fab2350/315966265360032000.bin, stamp_ns: 315966265360032000}
poses:
  file: ../../av2_7fab2350/sweep_poses_city_SE3_egovehicle.csv   # city_SE3_egovehicle per sweep
sensor:
  file: ../../av2_7fab2350/lidar_calibration_egovehicle_SE3_sensor.csv
  name: up_lidar       # rays start at the roof lidar (1.35 m ahead of the rear axle, 1.64 m up)
lane_map:
  file: ../../av2_7fab2350/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json
  format: av2
# The ego waits in the left-turn lane of an intersection; the route turns left across the
# oncoming lanes, whose far side is hidden behind the vehicles queued there.
route: [38114426, 38114349, 38114428, 38114332, 38109824]
ego:
  length_m: 4.87       # Argoverse 2 vehicle (Ford Fusion Hybrid) [m]
  width_m: 1.85        # [m]
  center_x_m: 1.42     # [m] the egovehicle frame sits on the rear axle; centre ~1.4 m ahead

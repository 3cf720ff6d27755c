#pragma once
// Lidar preprocessing before OctoMap fusion: finite points, range crop,
// ego-body removal, voxel-grid downsampling (PCL VoxelGrid), ground removal.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/base/point_cloud.hpp"

namespace srq::mapping {

struct PreprocessOptions : Validatable<PreprocessOptions> {
  /// [m] points closer than this (3D distance to the sensor origin) are dropped; 0 = off.
  double min_range_m = 0.0;
  /// [m] points farther than this (3D distance to the sensor origin) are dropped; matches the
  /// OctoMap insertion range (50 m: the visibility raster reaches as far each way).
  double max_range_m = 50.0;

  /// Ego body box, axis-aligned in the cloud frame and RELATIVE TO THE SENSOR ORIGIN [m]: points
  /// inside are the vehicle itself. Default: a car body around a roof lidar (~4.8 m x 2.2 m, sensor
  /// ~0.2 m above the roof), e.g. KITTI's HDL-64 (1.73 m above the road) or AV2's up_lidar.
  bool remove_ego_box = true;
  Eigen::Vector3d ego_box_min_m{-2.7, -1.1, -2.0};
  Eigen::Vector3d ego_box_max_m{2.7, 1.1, 0.3};

  /// [m] PCL VoxelGrid leaf size (one centroid per voxel, map frame); 0 = no downsampling. Equal
  /// to the OctoMap resolution (0.2 m): both grids are aligned at multiples of the leaf from the
  /// map origin, so each centroid falls in the voxel of its points and no end voxel is lost.
  double voxel_leaf_m = 0.2;

  /// Ground removal: grid min-z with slope-bounded propagation outward from the sensor (see
  /// preprocess.cpp for why this and not a single RANSAC plane).
  bool remove_ground = true;
  /// [m] cell size of the ground elevation grid.
  double ground_cell_m = 1.0;
  /// [-] largest ground slope accepted between neighbouring cells (rise/run); 0.2 = 11 deg, the
  /// steep end of public streets (~20 %).
  double ground_max_slope = 0.2;
  /// [m] slack added to the slope bound (curbs, lidar noise).
  double ground_step_tolerance_m = 0.1;
  /// [m] a point within this height above the interpolated ground is ground.
  double ground_height_threshold_m = 0.2;
  /// [m] radius around the sensor whose lowest cells seed the ground height.
  double ground_seed_radius_m = 10.0;
  /// [m] only cells whose lowest point is at least this far below the sensor can seed the ground
  /// (a roof lidar is >= 1 m above the road).
  double ground_seed_min_depth_m = 1.0;

  /// [azimuth bins] resolution of the per-azimuth farthest-return table (its coverage flags
  /// degenerate scans, see VisibilityOptions).
  int azimuth_bins = 720;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Runs a job on another thread; the future is ready when it has finished (holding its
/// exception, if any).
using Offload = std::function<std::future<void>(std::function<void()>)>;

struct PreprocessStats {
  std::size_t points_in = 0;                 ///< points given to preprocess
  std::size_t points_dropped_nonfinite = 0;  ///< NaN/Inf coordinates
  std::size_t points_dropped_range = 0;      ///< outside [min_range_m, max_range_m]
  std::size_t points_dropped_ego = 0;        ///< inside the ego body box
  std::size_t points_after_voxel = 0;        ///< after VoxelGrid (ground + non-ground)
  std::size_t points_ground = 0;             ///< classified as ground (after VoxelGrid)
  std::size_t points_out = 0;                ///< non-ground points returned
};

/// Everything preprocessing produces for the mapping pipeline (all in the map frame). Output
/// clouds carry no intensity (nothing downstream reads it; VoxelGrid runs on x, y, z only).
struct PreprocessResult {
  PointCloud non_ground;  ///< [m, map frame] obstacle candidates (input of OctoMap insertion)
  PointCloud ground;      ///< [m, map frame] ground returns (free-space evidence)
  /// [m, map frame] every finite return outside the ego box and beyond min_range_m (also those
  /// beyond max_range_m: their beams crossed the range), before VoxelGrid and ground removal:
  /// one beam each, the line-of-sight evidence of the visibility rasters.
  PointCloud returns;
  /// [m, map frame z] ground elevation, map-frame axes, centred on the sensor, cell ground_cell_m;
  /// every cell filled (cells with no ground seen inherit from their inner neighbours). Empty
  /// geometry when remove_ground is false.
  FloatGrid ground_elevation;
  /// [m] farthest horizontal range of any return (ground included, before the range crop) per
  /// azimuth bin of the map frame (bin k covers [-pi + k*2pi/n, -pi + (k+1)*2pi/n)), 0 = no return.
  std::vector<float> azimuth_max_range_m;
  PreprocessStats stats;
};

/// The full preprocessing of one cloud. Range crop and ego box act in the cloud frame around
/// `sensor_origin_cloud`; the cloud is then mapped into the map frame with `cloud_pose_map` (which
/// must keep z roughly up) and voxel-grid and ground removal run there.
/// `offload`, when given, runs a job on another thread (the result in the future): the range
/// crop then shares the cloud with it. The result is the same either way.
/// @throws InvalidArgument if !options.IsValid()
PreprocessResult preprocessFrame(const PointCloud& cloud, const Pose3d& cloud_pose_map,
                                 const Position3d& sensor_origin_cloud,
                                 const PreprocessOptions& options, const Offload& offload = {});

/// Non-ground points of a cloud whose frame is z-up with the sensor at `sensor_origin`.
PointCloud preprocess(const PointCloud& cloud, const Position3d& sensor_origin,
                      const PreprocessOptions& options, PreprocessStats* stats = nullptr);
/// Same with the sensor at the cloud frame's origin (KITTI .bin convention).
PointCloud preprocess(const PointCloud& cloud, const PreprocessOptions& options,
                      PreprocessStats* stats = nullptr);

/// Ground elevation [m] at a map position: bilinear between cell centres, clamped at the grid
/// edge; `fallback_z_m` for an empty grid.
double groundHeightAt(const FloatGrid& ground_elevation, const Position2d& p, double fallback_z_m);

}  // namespace srq::mapping

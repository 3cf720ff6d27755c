#pragma once
// 3D occupancy fusion over octomap::OcTree. OctoMap stays an
// implementation detail (pimpl): callers see points, positions and voxels only.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/point_cloud.hpp"

namespace srq::mapping {

/// How free space is integrated per insertion (the speed/accuracy trade-off, see
/// occupancy_map.cpp and the benchmark tests/mapping/mapping_bench.cpp).
enum class FreeSpaceMode {
  /// OctoMap's own ray casting (computeUpdate) from the sensor to every deduplicated end voxel:
  /// every traversed voxel gets a miss. Exact OctoMap semantics, slowest.
  kRayCast,
  /// Only voxels already occupied in the map are tested against the current scan's range image; a
  /// voxel the scan saw through gets a miss. Unknown space stays unknown (never marked free),
  /// which the raster does not need: its line of sight comes from the current scan.
  kRangeImage,
};

struct OctoMapOptions : Validatable<OctoMapOptions> {
  /// [m] OcTree leaf size (0.2 m: a pedestrian is two to three leaves wide).
  double resolution_m = 0.2;
  /// [m] rays longer than this are truncated (endpoint not marked occupied), as insertPointCloud.
  double max_range_m = 50.0;
  /// [-] sensor model: probability a hit/miss update stands for (OctoMap defaults 0.7 / 0.4).
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  /// [-] clamping bounds of the occupancy probability (OctoMap defaults 0.1192 / 0.971).
  double clamping_min = 0.1192;
  double clamping_max = 0.971;
  /// [-] occupancy probability above which a voxel counts as occupied (OctoMap default 0.5).
  double occupancy_threshold = 0.5;
  FreeSpaceMode free_space = FreeSpaceMode::kRangeImage;
  /// kRangeImage: [rad] azimuth / elevation bin of the range image (HDL-64: 0.17 deg x 0.4 deg).
  double range_image_azimuth_bin_rad = 0.0035;
  double range_image_elevation_bin_rad = 0.0070;
  /// kRangeImage: [m] a voxel counts as seen through only if the return behind it is at least this
  /// much farther (range noise, voxel extent).
  double range_image_margin_m = 0.5;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// What one insertion did.
struct InsertStats {
  std::size_t points = 0;        ///< points given
  std::size_t end_voxels = 0;    ///< distinct endpoint voxels marked as hits (after range cut)
  std::size_t free_updates = 0;  ///< voxels that received a miss
};

/// An occupied OcTree leaf (pruned leaves can be larger than the resolution).
struct OccupiedVoxel {
  Position3d center_m;  ///< [m, map frame]
  double size_m = 0.0;  ///< [m] edge length
};

class OccupancyMap {
 public:
  /// @throws InvalidArgument if !options.IsValid()
  explicit OccupancyMap(const OctoMapOptions& options = {});
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&& other) noexcept;
  OccupancyMap& operator=(OccupancyMap&& other) noexcept;
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  /// Integrates one scan: hits at the (deduplicated) end voxels of `cloud_map_frame` within
  /// max_range_m of `sensor_origin_map`, misses according to options.free_space.
  InsertStats insert(const PointCloud& cloud_map_frame, const Position3d& sensor_origin_map);
  /// Same, with extra returns (e.g. ground) that only give free-space evidence, never hits.
  InsertStats insert(const PointCloud& cloud_map_frame, const Position3d& sensor_origin_map,
                     const PointCloud& free_space_only_map_frame);

  /// Occupied leaves whose centre lies in the axis-aligned box [min_m, max_m] (map frame).
  std::vector<OccupiedVoxel> occupiedVoxelsInBox(const Position3d& min_m,
                                                 const Position3d& max_m) const;
  /// Occupancy probability at a map position; nullopt if the voxel is unknown.
  std::optional<double> occupancyAt(const Position3d& p_m) const;
  /// Known and above options().occupancy_threshold.
  bool isOccupied(const Position3d& p_m) const;

  /// Writes the tree as a binary .bt (octovis opens it). @throws IoError naming the file.
  void writeBt(const std::string& path) const;
  /// Leaves of the tree (occupied + free).
  std::size_t leafCount() const;
  void clear();
  const OctoMapOptions& options() const { return options_; }

 private:
  struct Impl;
  OctoMapOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::mapping

#include "srq/mapping/mapping_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "srq/risk/errors.hpp"

namespace srq::mapping {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Raster geometry around the sensor with its origin snapped to multiples of the resolution, so
// that OctoMap voxels of the same resolution (aligned at the map origin) map 1:1 onto cells.
GridGeometry rasterGeometry(const Position2d& center, const VisibilityOptions& o) {
  GridGeometry g = GridGeometry::centeredOn(center, o.size_x_m, o.size_y_m, o.resolution_m);
  g.origin_m.x() = std::round(g.origin_m.x() / o.resolution_m) * o.resolution_m;
  g.origin_m.y() = std::round(g.origin_m.y() / o.resolution_m) * o.resolution_m;
  return g;
}

}  // namespace

bool MappingOptions::IsValid(std::string* why) const {
  if (!preprocess.IsValid(why) || !octomap.IsValid(why) || !visibility.IsValid(why)) {
    return false;
  }
  if (visibility.resolution_m < octomap.resolution_m * 0.5) {
    if (why != nullptr) {
      *why =
          "visibility.resolution_m must be at least half of octomap.resolution_m (a voxel "
          "would leave holes in the footprint)";
    }
    return false;
  }
  return true;
}

std::vector<std::uint8_t> obstacleFootprint(const OccupancyMap& map, const GridGeometry& g,
                                            const FloatGrid& ground, double fallback_ground_z_m,
                                            const VisibilityOptions& o) {
  std::vector<std::uint8_t> fp(g.cellCount(), 0);
  double zmin = fallback_ground_z_m;
  double zmax = fallback_ground_z_m;
  if (!ground.values.empty()) {
    const auto [lo, hi] = std::minmax_element(ground.values.begin(), ground.values.end());
    zmin = *lo;
    zmax = *hi;
  }
  const Position3d box_min(g.origin_m.x(), g.origin_m.y(), zmin + o.height_min_m);
  const Position3d box_max(g.origin_m.x() + g.width * g.resolution_m,
                           g.origin_m.y() + g.height * g.resolution_m, zmax + o.height_max_m);
  for (const OccupiedVoxel& v : map.occupiedVoxelsInBox(box_min, box_max)) {
    const double gz = groundHeightAt(ground, v.center_m.head<2>(), fallback_ground_z_m);
    const double h = v.center_m.z() - gz;
    if (h < o.height_min_m || h > o.height_max_m) {
      continue;
    }
    // A pruned leaf can span several cells: mark every cell whose centre it covers.
    const double half = 0.5 * v.size_m;
    const CellIndex c0 = g.cellOfUnchecked(v.center_m.head<2>() - Position2d(half, half) +
                                           Position2d::Constant(0.5 * g.resolution_m));
    const CellIndex c1 = g.cellOfUnchecked(v.center_m.head<2>() + Position2d(half, half) -
                                           Position2d::Constant(0.5 * g.resolution_m));
    for (int y = std::max(0, c0.y()); y <= std::min(g.height - 1, c1.y()); ++y) {
      for (int x = std::max(0, c0.x()); x <= std::min(g.width - 1, c1.x()); ++x) {
        fp[g.linearIndex({x, y})] = 1;
      }
    }
  }
  return fp;
}

MappingPipeline::MappingPipeline(MappingOptions options)
    : options_(std::move(options)), map_([this] {
        std::string why;
        if (!options_.IsValid(&why)) {
          throw InvalidArgument("mapping options: " + why);
        }
        return options_.octomap;
      }()) {}

MappingFrameResult MappingPipeline::processFrame(const PointCloud& cloud,
                                                 const Pose3d& cloud_pose_map,
                                                 const Position3d& sensor_origin_cloud) {
  const auto t_start = Clock::now();
  MappingFrameResult r;
  r.sensor_origin_map = cloud_pose_map * sensor_origin_cloud;

  auto t0 = Clock::now();
  PreprocessResult pre =
      preprocessFrame(cloud, cloud_pose_map, sensor_origin_cloud, options_.preprocess);
  r.preprocess = pre.stats;
  r.times.preprocess_ms = msSince(t0);

  t0 = Clock::now();
  r.octomap = map_.insert(pre.non_ground, r.sensor_origin_map, pre.ground);
  r.times.octomap_ms = msSince(t0);

  t0 = Clock::now();
  const VisibilityOptions& vo = options_.visibility;
  const GridGeometry geometry = rasterGeometry(r.sensor_origin_map.head<2>(), vo);
  // Without a ground grid (remove_ground off) the ground is taken 1.7 m below the sensor.
  std::vector<std::uint8_t> fp =
      obstacleFootprint(map_, geometry, pre.ground_elevation, r.sensor_origin_map.z() - 1.7, vo);
  r.footprint_cells_raw = static_cast<std::size_t>(std::count(fp.begin(), fp.end(), 1));
  cleanFootprint(geometry, fp, vo);
  r.footprint_cells_clean = static_cast<std::size_t>(std::count(fp.begin(), fp.end(), 1));
  r.visibility =
      computeVisibility(geometry, fp, r.sensor_origin_map.head<2>(), vo, pre.azimuth_max_range_m);
  r.times.raster_ms = msSince(t0);

  r.cells_occupied = r.visibility.count(CellState::kOccupied);
  r.cells_visible = r.visibility.count(CellState::kVisible);
  r.cells_occluded = r.visibility.count(CellState::kOccluded);
  r.ground_elevation = std::move(pre.ground_elevation);
  ++frames_;
  r.times.total_ms = msSince(t_start);
  return r;
}

}  // namespace srq::mapping

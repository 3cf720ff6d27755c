// Preprocessing. PCL appears only here (VoxelGrid) and in cloud_io.cpp.
//
// Ground removal: why a slope-bounded elevation grid and not one RANSAC plane. Real streets are not
// planes: they are crowned, slope along the road, and meet raised sidewalks and driveways, so one
// plane fitted to a 100 m scan leaves whole stretches of road as "obstacle" (or eats low
// obstacles). We estimate a local ground height per cell (ground_cell_m) instead: the lowest
// return of each cell, accepted only if it is within ground_max_slope * cell + tolerance of the
// ground already estimated for the neighbouring cells closer to the sensor. Cells are visited in
// order of distance from the sensor, seeded by the lowest cells around it, so the estimate grows
// outward along the terrain like a flood fill and follows slopes, while a cell whose lowest return
// is a car body or a wall (too high above its inner neighbours) inherits the neighbours' ground
// instead. A point is ground if it lies within ground_height_threshold_m of the bilinearly
// interpolated ground. The same grid is the "above ground" reference of the raster's height band.
#include "srq/mapping/preprocess.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <future>
#include <limits>
#include <numbers>

#include "fast_math.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

constexpr float kNoPoint = std::numeric_limits<float>::infinity();

// PCL VoxelGrid (one centroid per occupied leaf). The PCL clouds are thread_local scratch buffers:
// a fresh 122k-point cloud per frame costs more in page faults than the filter itself. Intensity
// is not carried through (nothing downstream reads it), so PointXYZ halves the copy.
PointCloud voxelGrid(const PointCloud& in, double leaf_m) {
  thread_local pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  thread_local pcl::PointCloud<pcl::PointXYZ> filtered;
  pc->resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    (*pc)[i].getVector3fMap() = in.xyz[i];
  }
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const auto leaf = static_cast<float>(leaf_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(pc);
  grid.filter(filtered);
  PointCloud out;
  out.xyz.reserve(filtered.size());
  for (const auto& q : filtered) {
    out.xyz.emplace_back(q.getVector3fMap());
  }
  return out;
}

// The steps of estimateGround, in the order it runs them.

/// The lowest return of each cell of g (kNoPoint where there is none).
std::vector<float> lowestReturns(const PointCloud& cloud, const GridGeometry& g) {
  std::vector<float> min_z(g.cellCount(), kNoPoint);
  for (const auto& p : cloud.xyz) {
    const auto c = g.cellOf(Position2d(p.x(), p.y()));
    if (c) {
      float& m = min_z[g.linearIndex(*c)];
      m = std::min(m, p.z());
    }
  }
  return min_z;
}

/// The ground height the fill starts from: a low quantile of the cells near the sensor that lie
/// clearly below it.
float groundSeed(const std::vector<float>& min_z, const GridGeometry& g, const Position3d& sensor,
                 const PreprocessOptions& o) {
  std::vector<float> seeds;
  const double seed_r2 = o.ground_seed_radius_m * o.ground_seed_radius_m;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const float m = min_z[g.linearIndex({x, y})];
      if (m == kNoPoint || m > sensor.z() - o.ground_seed_min_depth_m) {
        continue;
      }
      if ((g.cellCenter({x, y}) - sensor.head<2>()).squaredNorm() <= seed_r2) {
        seeds.push_back(m);
      }
    }
  }
  auto seed = static_cast<float>(sensor.z() - 1.7);  // nothing seen: a typical roof mount
  if (!seeds.empty()) {
    const auto q = seeds.begin() + static_cast<std::ptrdiff_t>(seeds.size() / 4);
    std::nth_element(seeds.begin(), q, seeds.end());
    seed = *q;
  }
  return seed;
}

/// The cells of g as (squared distance, linear index) from the sensor cell sc, nearest first.
const std::vector<std::pair<int, int>>& distanceOrder(const GridGeometry& g, const CellIndex& sc) {
  // The grid is centred on the sensor, so the order only depends on the grid size: cached per
  // thread.
  thread_local std::vector<std::pair<int, int>> order;  // (squared distance, linear index)
  thread_local std::array<int, 3> order_key = {-1, -1, -1};
  if (order_key[0] != g.width || order_key[1] != g.height ||
      order_key[2] != sc.y() * g.width + sc.x()) {
    order.clear();
    order.reserve(g.cellCount());
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        const int dx = x - sc.x();
        const int dy = y - sc.y();
        order.emplace_back(dx * dx + dy * dy, static_cast<int>(g.linearIndex({x, y})));
      }
    }
    std::sort(order.begin(), order.end());
    order_key[0] = g.width;
    order_key[1] = g.height;
    order_key[2] = sc.y() * g.width + sc.x();
  }
  return order;
}

/// The slope-bounded fill (see the file comment): each cell in `order` takes its lowest return
/// if within the bound of its assigned neighbours' mean, else that mean. gap_m: per cell, the
/// distance [m] over which its estimate has not been confirmed by a return (0: observed).
void growGround(const GridGeometry& g, const std::vector<std::pair<int, int>>& order,
                const std::vector<float>& min_z, float seed, const PreprocessOptions& o,
                FloatGrid& ground, std::vector<float>& gap_m) {
  std::vector<std::uint8_t> assigned(g.cellCount(), 0);
  // [m] distance over which the estimate has not been confirmed by a return: a cell reached after
  // a gap in the returns (ring spacing grows with range) may differ by slope * (gap + cell).
  gap_m.assign(g.cellCount(), 0.0F);
  const auto slope = static_cast<float>(o.ground_max_slope);
  const auto cell = static_cast<float>(o.ground_cell_m);
  const auto tol = static_cast<float>(o.ground_step_tolerance_m);
  for (const auto& [d2, idx] : order) {
    const int x = idx % g.width;
    const int y = idx / g.width;
    float sum = 0.0F;
    int n = 0;
    float gap = std::numeric_limits<float>::infinity();
    for (int ny = std::max(0, y - 1); ny <= std::min(g.height - 1, y + 1); ++ny) {
      for (int nx = std::max(0, x - 1); nx <= std::min(g.width - 1, x + 1); ++nx) {
        const std::size_t j = g.linearIndex({nx, ny});
        if (assigned[j] != 0U) {
          sum += ground.values[j];
          gap = std::min(gap, gap_m[j]);
          ++n;
        }
      }
    }
    const float ref = n > 0 ? sum / static_cast<float>(n) : seed;
    if (n == 0) {
      gap = 0.0F;
    }
    const float bound = slope * (gap + cell) + tol;
    const auto i = static_cast<std::size_t>(idx);
    const float m = min_z[i];
    if (m != kNoPoint && m <= ref + bound && m >= ref - bound) {
      ground.values[i] = m;
      gap_m[i] = 0.0F;
    } else {
      ground.values[i] = ref;
      gap_m[i] = gap + cell;
    }
    assigned[i] = 1;
  }
}

/// Replaces each inherited value of ground (gap_m > 0) by the mean of the observed cells within
/// 2 cells.
void smoothInherited(const GridGeometry& g, const std::vector<float>& gap_m, FloatGrid& ground) {
  // Cells between two lidar rings inherited the inner ring's height; on a slope that is a
  // staircase. Replace each inherited value by the mean of the observed cells within 2 cells
  // (both rings), which halves the step.
  FloatGrid smoothed = ground;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t i = g.linearIndex({x, y});
      if (gap_m[i] == 0.0F) {
        continue;
      }
      float sum = 0.0F;
      int n = 0;
      for (int ny = std::max(0, y - 2); ny <= std::min(g.height - 1, y + 2); ++ny) {
        for (int nx = std::max(0, x - 2); nx <= std::min(g.width - 1, x + 2); ++nx) {
          const std::size_t j = g.linearIndex({nx, ny});
          if (gap_m[j] == 0.0F) {
            sum += ground.values[j];
            ++n;
          }
        }
      }
      if (n > 0) {
        smoothed.values[i] = sum / static_cast<float>(n);
      }
    }
  }
  ground = std::move(smoothed);
}

// Ground elevation grid (see the file comment).
FloatGrid estimateGround(const PointCloud& cloud, const Position3d& sensor,
                         const PreprocessOptions& o) {
  const double extent = 2.0 * o.max_range_m + 2.0 * o.ground_cell_m;
  const GridGeometry g =
      GridGeometry::centeredOn(sensor.head<2>(), extent, extent, o.ground_cell_m);
  const std::vector<float> min_z = lowestReturns(cloud, g);
  const float seed = groundSeed(min_z, g, sensor, o);
  // Visit cells by distance from the sensor cell.
  const CellIndex sc = g.cellOfUnchecked(sensor.head<2>());
  const std::vector<std::pair<int, int>>& order = distanceOrder(g, sc);
  FloatGrid ground = FloatGrid::zeros(g);
  std::vector<float> gap_m;
  growGround(g, order, min_z, seed, o, ground, gap_m);
  smoothInherited(g, gap_m, ground);
  return ground;
}

}  // namespace

std::optional<FieldError> PreprocessOptions::Validate() const {
  if (!(min_range_m >= 0.0) || !(max_range_m > min_range_m)) {
    return FieldError{"min_range_m", "and max_range_m need 0 <= min_range_m < max_range_m"};
  }
  if (remove_ego_box && !(ego_box_min_m.array() < ego_box_max_m.array()).all()) {
    return FieldError{"ego_box_min_m", "must be below ego_box_max_m on every axis"};
  }
  if (!(voxel_leaf_m >= 0.0)) {
    return FieldError{"voxel_leaf_m", "must be >= 0"};
  }
  if (remove_ground &&
      (!(ground_cell_m > 0.0) || !(ground_max_slope >= 0.0) || !(ground_step_tolerance_m >= 0.0) ||
       !(ground_height_threshold_m >= 0.0) || !(ground_seed_radius_m > 0.0))) {
    return FieldError{"ground_cell_m",
                      "and ground_seed_radius_m must be > 0, ground_max_slope, "
                      "ground_step_tolerance_m and ground_height_threshold_m >= 0"};
  }
  if (remove_ground && max_range_m / ground_cell_m > 5000.0) {
    return FieldError{"ground_cell_m",
                      "too small: ground grid too large (max_range_m / ground_cell_m > 5000)"};
  }
  if (azimuth_bins < 1 || azimuth_bins > 100000) {
    return FieldError{"azimuth_bins", "must be in [1, 100000]"};
  }
  return std::nullopt;
}

double groundHeightAt(const FloatGrid& ground, const Position2d& p, double fallback_z_m) {
  const GridGeometry& g = ground.geometry;
  if (g.width <= 0 || g.height <= 0) {
    return fallback_z_m;
  }
  // Continuous cell coordinates with cell centres at integers.
  const double u = (p.x() - g.origin_m.x()) / g.resolution_m - 0.5;
  const double v = (p.y() - g.origin_m.y()) / g.resolution_m - 0.5;
  const double uc = std::clamp(u, 0.0, static_cast<double>(g.width - 1));
  const double vc = std::clamp(v, 0.0, static_cast<double>(g.height - 1));
  const int x0 = std::min(static_cast<int>(uc), g.width - 1);
  const int y0 = std::min(static_cast<int>(vc), g.height - 1);
  const int x1 = std::min(x0 + 1, g.width - 1);
  const int y1 = std::min(y0 + 1, g.height - 1);
  const double fx = uc - x0;
  const double fy = vc - y0;
  const double a = ground.at({x0, y0}) * (1 - fx) + ground.at({x1, y0}) * fx;
  const double b = ground.at({x0, y1}) * (1 - fx) + ground.at({x1, y1}) * fx;
  return a * (1 - fy) + b * fy;
}

namespace {

/// The frame of the range crop: the cloud's pose in the map and its box and range bounds.
struct CropFrame {
  Eigen::Matrix3f rot;
  Eigen::Vector3f tr;
  Eigen::Vector3f s_cloud;  ///< sensor origin, cloud frame
  Eigen::Vector3f s_map;    ///< sensor origin, map frame
  Eigen::Vector3f box_min;
  Eigen::Vector3f box_max;
  float min_r2 = 0.0F;
  float max_r2 = 0.0F;
  double bins_per_rad = 0.0;
};

/// What the range crop keeps of a run of the cloud's points, in their order.
struct CropPart {
  std::vector<Point3f> returns;  ///< see PreprocessResult::returns (unless written elsewhere)
  PointCloud kept;               ///< returns within max_range_m (no intensity)
  std::vector<float> azimuth_max_range_m;
  std::size_t dropped_nonfinite = 0;
  std::size_t dropped_ego = 0;
  std::size_t dropped_range = 0;
};

/// Empties `part` and makes room for n_kept kept points and n_returns returns: the crop itself
/// then allocates nothing, whichever thread runs it.
void preparePart(std::size_t n_kept, std::size_t n_returns, int azimuth_bins, CropPart& part) {
  part.returns.clear();
  part.kept.xyz.clear();
  part.kept.intensity.clear();
  part.kept.xyz.reserve(n_kept);
  part.returns.reserve(n_returns);
  part.azimuth_max_range_m.assign(static_cast<std::size_t>(azimuth_bins), 0.0F);
  part.dropped_nonfinite = part.dropped_ego = part.dropped_range = 0;
}

/// The range crop of cloud points [begin, end) into `part`, prepared for them (preparePart),
/// and their returns into `returns` (with room for them).
void cropRun(const PointCloud& cloud, std::size_t begin, std::size_t end, const CropFrame& f,
             const PreprocessOptions& o, std::vector<Point3f>& returns, CropPart& part) {
  for (std::size_t i = begin; i < end; ++i) {
    const Point3f& p = cloud.xyz[i];
    if (!p.allFinite()) {
      ++part.dropped_nonfinite;
      continue;
    }
    const Eigen::Vector3f rel = p - f.s_cloud;
    if (o.remove_ego_box && (rel.array() >= f.box_min.array()).all() &&
        (rel.array() <= f.box_max.array()).all()) {
      ++part.dropped_ego;
      continue;
    }
    const Eigen::Vector3f pm = f.rot * p + f.tr;
    const Eigen::Vector3f dm = pm - f.s_map;
    // Farthest return per azimuth, before the range crop (azimuth coverage of the scan).
    const float hr = std::sqrt(dm.x() * dm.x() + dm.y() * dm.y());
    if (hr > 0.0F) {
      int bin =
          static_cast<int>((detail::fastAtan2(dm.y(), dm.x()) + std::numbers::pi) * f.bins_per_rad);
      bin = std::clamp(bin, 0, o.azimuth_bins - 1);
      float& best = part.azimuth_max_range_m[static_cast<std::size_t>(bin)];
      best = std::max(best, hr);
    }
    const float d2 = rel.squaredNorm();
    if (d2 < f.min_r2) {
      ++part.dropped_range;
      continue;
    }
    // Visibility evidence: a beam that ended beyond the range still passed through the cells
    // within it.
    returns.push_back(pm);
    if (d2 > f.max_r2) {
      ++part.dropped_range;
      continue;
    }
    part.kept.xyz.push_back(pm);
  }
}

/// Below this many points the crop runs on the calling thread alone: handing half of it over
/// costs more than it saves.
constexpr std::size_t kMinPointsToShare = 20000;

}  // namespace

PreprocessResult preprocessFrame(const PointCloud& cloud, const Pose3d& cloud_pose_map,
                                 const Position3d& sensor_origin_cloud, const PreprocessOptions& o,
                                 const Offload& offload) {
  std::string why;
  if (!o.IsValid(&why)) {
    throw InvalidArgument(why);
  }
  PreprocessResult r;
  r.stats.points_in = cloud.size();

  CropFrame f;
  f.rot = cloud_pose_map.linear().cast<float>();
  f.tr = cloud_pose_map.translation().cast<float>();
  f.s_cloud = sensor_origin_cloud.cast<float>();
  f.s_map = f.rot * f.s_cloud + f.tr;
  f.box_min = o.ego_box_min_m.cast<float>();
  f.box_max = o.ego_box_max_m.cast<float>();
  f.min_r2 = static_cast<float>(o.min_range_m * o.min_range_m);
  f.max_r2 = static_cast<float>(o.max_range_m * o.max_range_m);
  f.bins_per_rad = o.azimuth_bins / (2.0 * std::numbers::pi);

  // The crop is independent per point: with a second thread this one takes the first half of
  // the cloud and the other thread the second, and the halves are joined in order, so the result
  // is the single-threaded one exactly. The first half's returns go straight into the result;
  // the rest are scratch buffers of this thread (thread_local: no page faults per frame), sized
  // here: a crop that allocated on the other thread would change that thread's heap under the
  // scratch of its own jobs (a fresh pipeline's worker then faulted the evidence's buffers in at
  // twice the frame time).
  thread_local std::array<CropPart, 2> parts;
  CropPart& first = parts[0];
  CropPart& second = parts[1];
  const bool shared = offload && cloud.size() >= kMinPointsToShare;
  const std::size_t split = shared ? cloud.size() / 2 : cloud.size();
  // The first part's kept points are joined by the second's; its returns go into the result.
  preparePart(cloud.size(), 0, o.azimuth_bins, first);
  preparePart(cloud.size() - split, cloud.size() - split, o.azimuth_bins, second);
  r.returns.xyz.reserve(cloud.size());
  if (shared) {
    std::future<void> pending =
        offload([&] { cropRun(cloud, split, cloud.size(), f, o, second.returns, second); });
    try {
      cropRun(cloud, 0, split, f, o, r.returns.xyz, first);
    } catch (...) {
      pending.wait();  // the job reads this frame's locals
      throw;
    }
    pending.get();
  } else {
    cropRun(cloud, 0, split, f, o, r.returns.xyz, first);
  }
  r.stats.points_dropped_nonfinite = first.dropped_nonfinite + second.dropped_nonfinite;
  r.stats.points_dropped_ego = first.dropped_ego + second.dropped_ego;
  r.stats.points_dropped_range = first.dropped_range + second.dropped_range;
  r.azimuth_max_range_m.resize(first.azimuth_max_range_m.size());
  std::transform(first.azimuth_max_range_m.begin(), first.azimuth_max_range_m.end(),
                 second.azimuth_max_range_m.begin(), r.azimuth_max_range_m.begin(),
                 [](float u, float v) { return std::max(u, v); });
  r.returns.xyz.insert(r.returns.xyz.end(), second.returns.begin(), second.returns.end());
  // Points that survive the crop.
  first.kept.xyz.insert(first.kept.xyz.end(), second.kept.xyz.begin(), second.kept.xyz.end());
  const PointCloud& kept = first.kept;
  const bool voxelize = o.voxel_leaf_m > 0.0 && !kept.empty();
  const PointCloud voxelized = voxelize ? voxelGrid(kept, o.voxel_leaf_m) : PointCloud{};
  const PointCloud& pts = voxelize ? voxelized : kept;
  r.stats.points_after_voxel = pts.size();

  if (!o.remove_ground) {
    r.non_ground = pts;
  } else {
    r.ground_elevation = estimateGround(pts, f.s_map.cast<double>(), o);
    const auto thr = static_cast<float>(o.ground_height_threshold_m);
    r.non_ground.xyz.reserve(pts.size());
    for (const Point3f& p : pts.xyz) {
      const auto gz = static_cast<float>(
          groundHeightAt(r.ground_elevation, Position2d(p.x(), p.y()), f.s_map.z()));
      ((p.z() - gz < thr) ? r.ground : r.non_ground).xyz.push_back(p);
    }
  }
  r.stats.points_ground = r.ground.size();
  r.stats.points_out = r.non_ground.size();
  return r;
}

PointCloud preprocess(const PointCloud& cloud, const Position3d& sensor_origin,
                      const PreprocessOptions& options, PreprocessStats* stats) {
  PreprocessResult r = preprocessFrame(cloud, Pose3d::Identity(), sensor_origin, options);
  if (stats != nullptr) {
    *stats = r.stats;
  }
  return std::move(r.non_ground);
}

PointCloud preprocess(const PointCloud& cloud, const PreprocessOptions& options,
                      PreprocessStats* stats) {
  return preprocess(cloud, Position3d::Zero(), options, stats);
}

}  // namespace srq::mapping

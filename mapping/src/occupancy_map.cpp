// OccupancyMap over octomap::OcTree.
//
// Speed (numbers in tests/mapping/mapping_bench.cpp). A plain
// OcTree::insertPointCloud of a KITTI frame's ~65k non-ground points at 0.2 m / 50 m costs
// ~280-420 ms here, and almost all of it is free space: the rays traverse ~275k distinct free
// voxels, each inserted into a hash set and then descended to in the tree, while the scan has only
// ~15k distinct end voxels. Deduplicating rays by end voxel (kRayCast below) removes only the
// duplicate endpoints, not the free-space work. So the default, kRangeImage, changes what free
// space is used for: the raster takes line of sight from the CURRENT scan (2D ray casting in
// visibility_raster.cpp), so OctoMap's free space is only needed to erase stale obstacles (a car
// that drove away) when frames are fused. We therefore update free space only where it matters,
// on voxels the map holds as occupied: each is projected into a range image of the current scan
// (all returns, ground included) and gets a miss if the scan saw through it (a return in its
// direction farther than the voxel by range_image_margin_m); a direction without a return is no
// evidence and clears nothing. Cost is O(points + occupied voxels)
// instead of O(ray length x rays), ~10x less. Hits are integrated per distinct end voxel (sorted
// packed keys, lazy updates, one updateInnerOccupancy), which keeps log-odds fusion unchanged
// for obstacles. Trade-off: space that was never occupied stays unknown in the tree (and in the
// .bt), since nothing downstream reads it; kRayCast keeps full OctoMap semantics for tools that do.
#include "srq/mapping/occupancy_map.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "fast_math.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

std::uint64_t packKey(const octomap::OcTreeKey& k) {
  return (static_cast<std::uint64_t>(k[0]) << 32U) | (static_cast<std::uint64_t>(k[1]) << 16U) |
         static_cast<std::uint64_t>(k[2]);
}
octomap::OcTreeKey unpackKey(std::uint64_t v) {
  return {static_cast<octomap::key_type>((v >> 32U) & 0xFFFFU),
          static_cast<octomap::key_type>((v >> 16U) & 0xFFFFU),
          static_cast<octomap::key_type>(v & 0xFFFFU)};
}

// Minimum range per (azimuth, elevation) bin of the current scan, +inf where nothing returned.
class RangeImage {
 public:
  RangeImage(double az_bin_rad, double el_bin_rad)
      : az_bins_(static_cast<int>(std::ceil(2.0 * std::numbers::pi / az_bin_rad))),
        el_bins_(static_cast<int>(std::ceil(std::numbers::pi / el_bin_rad))),
        az_scale_(az_bins_ / (2.0 * std::numbers::pi)),
        el_scale_(el_bins_ / std::numbers::pi),
        range_(scratch()) {
    // A thread_local buffer: a fresh 3 MB image per scan would cost more in page faults than
    // filling it.
    range_.assign(static_cast<std::size_t>(az_bins_) * static_cast<std::size_t>(el_bins_),
                  std::numeric_limits<float>::infinity());
  }

  void add(const Eigen::Vector3f& d) {
    const float r = d.norm();
    if (r > 0.0F) {
      float& v = range_[bin(d, r)];
      v = std::min(v, r);
    }
  }
  /// Range of the bin containing direction d (|d| = r > 0).
  float rangeAt(const Eigen::Vector3f& d, float r) const { return range_[bin(d, r)]; }

 private:
  std::size_t bin(const Eigen::Vector3f& d, float r) const {
    const double az = detail::fastAtan2(d.y(), d.x()) + std::numbers::pi;
    const double el = detail::fastAtan2(d.z(), std::sqrt(std::max(0.0F, r * r - d.z() * d.z()))) +
                      0.5 * std::numbers::pi;
    const int a = std::clamp(static_cast<int>(az * az_scale_), 0, az_bins_ - 1);
    const int e = std::clamp(static_cast<int>(el * el_scale_), 0, el_bins_ - 1);
    return static_cast<std::size_t>(e) * static_cast<std::size_t>(az_bins_) +
           static_cast<std::size_t>(a);
  }
  static std::vector<float>& scratch() {
    thread_local std::vector<float> buffer;
    return buffer;
  }
  int az_bins_;
  int el_bins_;
  double az_scale_;
  double el_scale_;
  std::vector<float>& range_;
};

}  // namespace

struct OccupancyMap::Impl {
  explicit Impl(const OctoMapOptions& o) : tree(o.resolution_m) {
    tree.setProbHit(o.prob_hit);
    tree.setProbMiss(o.prob_miss);
    tree.setClampingThresMin(o.clamping_min);
    tree.setClampingThresMax(o.clamping_max);
    tree.setOccupancyThres(o.occupancy_threshold);
  }
  octomap::OcTree tree;
};

std::optional<FieldError> OctoMapOptions::Validate() const {
  if (!(resolution_m >= 0.01 && resolution_m <= 10.0)) {
    return FieldError{"resolution_m", "must be in [0.01, 10]"};
  }
  if (!(max_range_m > 0.0)) {
    return FieldError{"max_range_m", "must be > 0"};
  }
  // OcTree keys are 16 bit: the map spans 65536 * resolution around the origin.
  if (!(prob_hit > 0.5 && prob_hit < 1.0) || !(prob_miss > 0.0 && prob_miss < 0.5)) {
    return FieldError{"prob_hit", "and prob_miss need 0.5 < prob_hit < 1 and 0 < prob_miss < 0.5"};
  }
  if (!(clamping_min > 0.0 && clamping_min < occupancy_threshold &&
        occupancy_threshold < clamping_max && clamping_max < 1.0)) {
    return FieldError{
        "clamping_min",
        "and clamping_max need 0 < clamping_min < occupancy_threshold < clamping_max < 1"};
  }
  if (!(range_image_azimuth_bin_rad > 1e-4 && range_image_azimuth_bin_rad < 1.0) ||
      !(range_image_elevation_bin_rad > 1e-4 && range_image_elevation_bin_rad < 1.0)) {
    return FieldError{"range_image_azimuth_bin_rad",
                      "and range_image_elevation_bin_rad must be in (1e-4, 1) rad"};
  }
  if (!(range_image_margin_m >= 0.0)) {
    return FieldError{"range_image_margin_m", "must be >= 0"};
  }
  return std::nullopt;
}

OccupancyMap::OccupancyMap(const OctoMapOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    throw InvalidArgument(why);
  }
  impl_ = std::make_unique<Impl>(options_);
}
OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

InsertStats OccupancyMap::insert(const PointCloud& cloud_map_frame,
                                 const Position3d& sensor_origin_map) {
  return insert(cloud_map_frame, sensor_origin_map, PointCloud{});
}

InsertStats OccupancyMap::insert(const PointCloud& cloud_map_frame,
                                 const Position3d& sensor_origin_map,
                                 const PointCloud& free_space_only_map_frame) {
  octomap::OcTree& tree = impl_->tree;
  InsertStats stats;
  stats.points = cloud_map_frame.size();
  const Eigen::Vector3f origin = sensor_origin_map.cast<float>();
  const auto max_r2 = static_cast<float>(options_.max_range_m * options_.max_range_m);

  // Distinct end voxels within range (rays are deduplicated by end voxel).
  std::vector<std::uint64_t> hits;
  hits.reserve(cloud_map_frame.size());
  for (const auto& p : cloud_map_frame.xyz) {
    if ((p - origin).squaredNorm() > max_r2) {
      continue;
    }
    octomap::OcTreeKey key;
    if (tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) {
      hits.push_back(packKey(key));
    }
  }
  std::sort(hits.begin(), hits.end());
  hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
  stats.end_voxels = hits.size();

  if (options_.free_space == FreeSpaceMode::kRangeImage) {
    RangeImage image(options_.range_image_azimuth_bin_rad, options_.range_image_elevation_bin_rad);
    for (const auto& p : cloud_map_frame.xyz) {
      image.add(p - origin);
    }
    for (const auto& p : free_space_only_map_frame.xyz) {
      image.add(p - origin);
    }
    const auto r = static_cast<float>(options_.max_range_m);
    const octomap::point3d lo(origin.x() - r, origin.y() - r, origin.z() - r);
    const octomap::point3d hi(origin.x() + r, origin.y() + r, origin.z() + r);
    const auto margin = static_cast<float>(options_.range_image_margin_m);
    std::vector<octomap::OcTreeKey> misses;
    for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) {
        continue;
      }
      const octomap::point3d c = it.getCoordinate();
      const Eigen::Vector3f d(c.x() - origin.x(), c.y() - origin.y(), c.z() - origin.z());
      const float dist = d.norm();
      if (dist <= 0.0F || dist * dist > max_r2) {
        continue;
      }
      // A bin without a return holds no evidence: no beam of this scan went that way (the
      // sensor's azimuth and elevation steps are coarser than the bins, or nothing returned), so
      // the voxel keeps what earlier scans saw. Clearing it there would erase, every frame, the
      // facades a lidar hits at grazing angles between its beams.
      const float seen_m = image.rangeAt(d, dist);
      if (std::isfinite(seen_m) &&
          seen_m > dist + margin + 0.5F * static_cast<float>(it.getSize()) &&
          !std::binary_search(hits.begin(), hits.end(), packKey(it.getKey()))) {
        misses.push_back(it.getKey());
      }
    }
    for (const auto& k : misses) {
      tree.updateNode(k, false, true);
    }
    stats.free_updates = misses.size();
  } else {
    // OctoMap's own ray casting, one ray per distinct end voxel plus one per free-only point.
    octomap::Pointcloud ends;
    for (const std::uint64_t v : hits) {
      ends.push_back(tree.keyToCoord(unpackKey(v)));
    }
    octomap::KeySet free_keys;
    octomap::KeySet occupied_keys;
    const octomap::point3d o(origin.x(), origin.y(), origin.z());
    tree.computeUpdate(ends, o, free_keys, occupied_keys, options_.max_range_m);
    octomap::KeyRay ray;
    for (const auto& p : free_space_only_map_frame.xyz) {
      const octomap::point3d e(p.x(), p.y(), p.z());
      if (tree.computeRayKeys(o, e, ray)) {
        free_keys.insert(ray.begin(), ray.end());
      }
    }
    for (const auto& k : free_keys) {
      if (!std::binary_search(hits.begin(), hits.end(), packKey(k))) {
        tree.updateNode(k, false, true);
        ++stats.free_updates;
      }
    }
  }
  for (const std::uint64_t v : hits) {
    tree.updateNode(unpackKey(v), true, true);
  }
  tree.updateInnerOccupancy();
  return stats;
}

std::vector<OccupiedVoxel> OccupancyMap::occupiedVoxelsInBox(const Position3d& min_m,
                                                             const Position3d& max_m) const {
  const octomap::OcTree& tree = impl_->tree;
  std::vector<OccupiedVoxel> out;
  const octomap::point3d lo(static_cast<float>(min_m.x()), static_cast<float>(min_m.y()),
                            static_cast<float>(min_m.z()));
  const octomap::point3d hi(static_cast<float>(max_m.x()), static_cast<float>(max_m.y()),
                            static_cast<float>(max_m.z()));
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) {
      const octomap::point3d c = it.getCoordinate();
      const Position3d center(c.x(), c.y(), c.z());
      if ((center.array() >= min_m.array()).all() && (center.array() <= max_m.array()).all()) {
        out.push_back({center, it.getSize()});
      }
    }
  }
  return out;
}

std::optional<double> OccupancyMap::occupancyAt(const Position3d& p) const {
  const octomap::OcTreeNode* node = impl_->tree.search(p.x(), p.y(), p.z());
  if (node == nullptr) {
    return std::nullopt;
  }
  return node->getOccupancy();
}

bool OccupancyMap::isOccupied(const Position3d& p) const {
  const auto occ = occupancyAt(p);
  return occ && *occ > options_.occupancy_threshold;
}

namespace {

/// Sends the process's stderr (fd 2) to /dev/null for its lifetime. liboctomap prints progress
/// ("Writing N nodes to output stream... done.") with fprintf(stderr) from inside the library,
/// so neither std::cerr nor a stream buffer can catch it. Only for short calls without other
/// threads logging (writing the .bt happens after the frames are processed).
class StderrSilencer {
 public:
  StderrSilencer() : saved_((std::fflush(stderr), ::dup(STDERR_FILENO))) {
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null_fd >= 0) {
      ::dup2(null_fd, STDERR_FILENO);
    }
    if (null_fd >= 0) {
      ::close(null_fd);
    }
  }
  ~StderrSilencer() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  StderrSilencer(const StderrSilencer&) = delete;
  StderrSilencer& operator=(const StderrSilencer&) = delete;
  StderrSilencer(StderrSilencer&&) = delete;
  StderrSilencer& operator=(StderrSilencer&&) = delete;

 private:
  int saved_;  ///< the original stderr, or -1 when dup failed (then nothing is redirected)
};

}  // namespace

void OccupancyMap::writeBt(const std::string& path) const {
  bool ok = false;
  {
    const StderrSilencer quiet;
    ok = impl_->tree.writeBinaryConst(path);
  }
  if (!ok) {
    throw IoError(path + ": cannot write OctoMap .bt file");
  }
}

std::size_t OccupancyMap::leafCount() const { return impl_->tree.getNumLeafNodes(); }

void OccupancyMap::clear() { impl_->tree.clear(); }

}  // namespace srq::mapping

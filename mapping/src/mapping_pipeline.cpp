#include "srq/mapping/mapping_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <future>
#include <limits>
#include <mutex>
#include <thread>

#include "srq/base/clock.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

using Clock = std::chrono::steady_clock;

// Raster geometry around the sensor with its origin snapped to multiples of the resolution, so
// that OctoMap voxels of the same resolution (aligned at the map origin) map 1:1 onto cells.
GridGeometry rasterGeometry(const Position2d& center, const VisibilityOptions& o) {
  GridGeometry g = GridGeometry::centeredOn(center, o.size_x_m, o.size_y_m, o.resolution_m);
  g.origin_m.x() = std::round(g.origin_m.x() / o.resolution_m) * o.resolution_m;
  g.origin_m.y() = std::round(g.origin_m.y() / o.resolution_m) * o.resolution_m;
  return g;
}

// The ego's own body (the preprocessing ego box, axis-aligned in the cloud frame around the
// sensor) is VISIBLE: no other road user can stand where the ego stands, although no beam can
// reach the ground under it. Footprint cells stay OCCUPIED.
void markEgoBody(const Pose3d& cloud_pose_map, const Position3d& sensor_origin_cloud,
                 const PreprocessOptions& o, VisibilityGrid& v) {
  const GridGeometry& g = v.geometry;
  const Pose3d map_to_cloud = cloud_pose_map.inverse();
  Position2d lo = Position2d::Constant(std::numeric_limits<double>::infinity());
  Position2d hi = -lo;
  for (const double x : {o.ego_box_min_m.x(), o.ego_box_max_m.x()}) {
    for (const double y : {o.ego_box_min_m.y(), o.ego_box_max_m.y()}) {
      const Position3d c = cloud_pose_map * (sensor_origin_cloud + Position3d(x, y, 0.0));
      lo = lo.cwiseMin(c.head<2>());
      hi = hi.cwiseMax(c.head<2>());
    }
  }
  const CellIndex c0 = g.cellOfUnchecked(lo);
  const CellIndex c1 = g.cellOfUnchecked(hi);
  const double z = (cloud_pose_map * sensor_origin_cloud).z();
  for (int y = std::max(0, c0.y()); y <= std::min(g.height - 1, c1.y()); ++y) {
    for (int x = std::max(0, c0.x()); x <= std::min(g.width - 1, c1.x()); ++x) {
      const Position2d m = g.cellCenter({x, y});
      const Position3d rel = map_to_cloud * Position3d(m.x(), m.y(), z) - sensor_origin_cloud;
      if (rel.x() >= o.ego_box_min_m.x() && rel.x() <= o.ego_box_max_m.x() &&
          rel.y() >= o.ego_box_min_m.y() && rel.y() <= o.ego_box_max_m.y()) {
        CellState& s = v.at({x, y});
        if (s != CellState::kOccupied) {
          s = CellState::kVisible;
        }
      }
    }
  }
}

}  // namespace

std::optional<FieldError> MappingOptions::Validate() const {
  if (auto e = nestedError("preprocess", preprocess.Validate())) {
    return e;
  }
  if (auto e = nestedError("octomap", octomap.Validate())) {
    return e;
  }
  if (auto e = nestedError("visibility", visibility.Validate())) {
    return e;
  }
  if (visibility.resolution_m < octomap.resolution_m * 0.5) {
    return FieldError{"visibility.resolution_m",
                      "must be at least half of octomap.resolution_m (a voxel would leave holes "
                      "in the footprint)"};
  }
  return std::nullopt;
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

/// One long-lived thread that runs one job at a time. Long-lived rather than a std::async per
/// frame: the evidence keeps megabyte scratch buffers thread_local, and a fresh thread would
/// fault them in again on every frame.
class MappingPipeline::Worker {
 public:
  Worker() : thread_([this] { loop(); }) {}
  ~Worker() {
    {
      const std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  Worker(Worker&&) = delete;
  Worker& operator=(Worker&&) = delete;

  /// Runs `job` on the worker; the future holds its result or exception.
  template <typename R>
  std::future<R> run(std::function<R()> job) {
    auto task = std::make_shared<std::packaged_task<R()>>(std::move(job));
    std::future<R> result = task->get_future();
    {
      const std::lock_guard lock(mu_);
      job_ = [task] { (*task)(); };
    }
    cv_.notify_all();
    return result;
  }

 private:
  void loop() {
    std::unique_lock lock(mu_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || job_; });
      if (stop_) {
        return;
      }
      std::function<void()> job = std::move(job_);
      job_ = nullptr;
      lock.unlock();
      job();  // a packaged_task: its exception goes to the future
      lock.lock();
    }
  }

  std::mutex mu_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool stop_ = false;
  std::thread thread_;  // last: started after the members it uses
};

MappingPipeline::MappingPipeline(MappingOptions options)
    : options_(std::move(options)), map_([this] {
        std::string why;
        if (!options_.IsValid(&why)) {
          throw InvalidArgument("mapping options: " + why);
        }
        return options_.octomap;
      }()) {
  if (options_.parallel_evidence) {
    worker_ = std::make_unique<Worker>();
  }
}

MappingPipeline::~MappingPipeline() = default;
MappingPipeline::MappingPipeline(MappingPipeline&&) noexcept = default;
MappingPipeline& MappingPipeline::operator=(MappingPipeline&&) noexcept = default;

MappingFrameResult MappingPipeline::processFrame(const PointCloud& cloud,
                                                 const Pose3d& cloud_pose_map,
                                                 const Position3d& sensor_origin_cloud) {
  const auto t_start = Clock::now();
  MappingFrameResult r;
  r.sensor_origin_map = cloud_pose_map * sensor_origin_cloud;

  auto t0 = Clock::now();
  // The worker is idle until the evidence job: it takes half of the range crop.
  Offload offload;
  if (worker_) {
    offload = [this](std::function<void()> job) { return worker_->run(std::move(job)); };
  }
  PreprocessResult pre =
      preprocessFrame(cloud, cloud_pose_map, sensor_origin_cloud, options_.preprocess, offload);
  r.preprocess = pre.stats;
  r.times.preprocess_ms = msSince(t0);

  // The evidence needs only the scan and the ground: with a worker it runs while the OctoMap is
  // updated and the footprint extracted (the footprint is laid over it at the end either way).
  const VisibilityOptions& vo = options_.visibility;
  const GridGeometry geometry = rasterGeometry(r.sensor_origin_map.head<2>(), vo);
  // Degenerate scans (blocked or failing lidar) give no evidence at all: absence of returns is
  // never visibility.
  const auto bins = static_cast<double>(std::max<std::size_t>(1, pre.azimuth_max_range_m.size()));
  r.azimuth_coverage = static_cast<double>(std::count_if(pre.azimuth_max_range_m.begin(),
                                                         pre.azimuth_max_range_m.end(),
                                                         [](float v) { return v > 0.0F; })) /
                       bins;
  r.points_in_range = pre.returns.size();
  r.scan_degenerate = r.points_in_range < static_cast<std::size_t>(vo.degenerate_min_points) ||
                      r.azimuth_coverage < vo.degenerate_min_azimuth_coverage;
  const PointCloud no_returns;
  // Without a ground grid (remove_ground off) the ground is taken 1.7 m below the sensor.
  const double fallback_ground_z_m = r.sensor_origin_map.z() - 1.7;
  std::function<std::vector<VisibilityGrid>()> evidence = [&] {
    return evidenceRasters(geometry, r.scan_degenerate ? no_returns : pre.returns,
                           r.sensor_origin_map, pre.ground_elevation, fallback_ground_z_m,
                           {vo.pedestrian_height_m, vo.vehicle_height_m}, vo);
  };
  std::future<std::vector<VisibilityGrid>> pending;
  if (worker_) {
    pending = worker_->run(evidence);  // a copy: the job holds references only
  }
  std::vector<std::uint8_t> fp;
  try {
    t0 = Clock::now();
    r.octomap = map_.insert(pre.non_ground, r.sensor_origin_map, pre.ground);
    r.times.octomap_ms = msSince(t0);

    t0 = Clock::now();
    fp = obstacleFootprint(map_, geometry, pre.ground_elevation, fallback_ground_z_m, vo);
    r.footprint_cells_raw = static_cast<std::size_t>(std::count(fp.begin(), fp.end(), 1));
    cleanFootprint(geometry, fp, vo);
    r.footprint_cells_clean = static_cast<std::size_t>(std::count(fp.begin(), fp.end(), 1));
  } catch (...) {
    if (pending.valid()) {
      pending.wait();  // the job reads this frame's locals
    }
    throw;
  }
  std::vector<VisibilityGrid> rasters = pending.valid() ? pending.get() : evidence();
  overlayFootprint(fp, rasters);
  r.visibility = std::move(rasters[0]);
  r.visibility_vehicle = std::move(rasters[1]);
  if (!r.scan_degenerate && options_.preprocess.remove_ego_box) {
    markEgoBody(cloud_pose_map, sensor_origin_cloud, options_.preprocess, r.visibility);
    markEgoBody(cloud_pose_map, sensor_origin_cloud, options_.preprocess, r.visibility_vehicle);
  }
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

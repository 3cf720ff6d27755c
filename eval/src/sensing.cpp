#include "srq/eval/sensing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "srq/eval/lidar.hpp"
#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/mapping/visibility_raster.hpp"

namespace srq::eval {

void rasterizeConvex(const GridGeometry& g, const std::vector<Position2d>& polygon,
                     std::vector<std::uint8_t>& footprint) {
  double ymin = polygon.front().y();
  double ymax = ymin;
  for (const Position2d& p : polygon) {
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  const int j0 =
      std::max(0, static_cast<int>(std::floor((ymin - g.origin_m.y()) / g.resolution_m)));
  const int j1 = std::min(g.height - 1,
                          static_cast<int>(std::floor((ymax - g.origin_m.y()) / g.resolution_m)));
  for (int j = j0; j <= j1; ++j) {
    const double y0 = g.origin_m.y() + j * g.resolution_m;
    const double y1 = y0 + g.resolution_m;
    // x-extent of the polygon inside the band [y0, y1]: clip every edge to the band.
    double xlo = std::numeric_limits<double>::infinity();
    double xhi = -xlo;
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const Position2d& a = polygon[k];
      const Position2d& b = polygon[(k + 1) % polygon.size()];
      double t0 = 0.0;
      double t1 = 1.0;
      const double dy = b.y() - a.y();
      if (std::abs(dy) < 1e-12) {
        if (a.y() < y0 || a.y() > y1) {
          continue;
        }
      } else {
        double ta = (y0 - a.y()) / dy;
        double tb = (y1 - a.y()) / dy;
        if (ta > tb) {
          std::swap(ta, tb);
        }
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) {
          continue;
        }
      }
      const double xa = a.x() + t0 * (b.x() - a.x());
      const double xb = a.x() + t1 * (b.x() - a.x());
      xlo = std::min({xlo, xa, xb});
      xhi = std::max({xhi, xa, xb});
    }
    if (!(xlo <= xhi)) {
      continue;
    }
    const int i0 =
        std::max(0, static_cast<int>(std::floor((xlo - g.origin_m.x()) / g.resolution_m)));
    const int i1 = std::min(g.width - 1,
                            static_cast<int>(std::floor((xhi - g.origin_m.x()) / g.resolution_m)));
    for (int i = i0; i <= i1; ++i) {
      footprint[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.width) +
                static_cast<std::size_t>(i)] = 1;
    }
  }
}

bool agentInLineOfSight(const ConvexPrism& agent, const std::vector<ConvexPrism>& statics,
                        const Position2d& sensor_xy_m, double range_m, double min_block_height_m) {
  std::vector<Position2d> samples;
  const auto& poly = agent.polygon_m;
  Position2d c = Position2d::Zero();
  for (std::size_t k = 0; k < poly.size(); ++k) {
    samples.push_back(poly[k]);
    samples.emplace_back(0.5 * (poly[k] + poly[(k + 1) % poly.size()]));
    c += poly[k];
  }
  samples.emplace_back(c / static_cast<double>(poly.size()));
  for (const Position2d& p : samples) {
    if ((p - sensor_xy_m).norm() > range_m) {
      continue;
    }
    bool blocked = false;
    for (const ConvexPrism& s : statics) {
      if (s.height_m >= min_block_height_m && segmentBlocked(sensor_xy_m, p, s.polygon_m)) {
        blocked = true;
        break;
      }
    }
    if (!blocked) {
      return true;
    }
  }
  return false;
}

struct Sensor::Impl {
  SensingOptions options;
  mapping::VisibilityOptions visibility;
  std::unique_ptr<mapping::MappingPipeline> pipeline;
};

Sensor::Sensor(const SensingOptions& options, const mapping::MappingOptions& mapping)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  mapping::MappingOptions m = mapping;
  m.visibility.size_x_m = options.grid_size_m;
  m.visibility.size_y_m = options.grid_size_m;
  m.visibility.max_range_m = options.range_m;
  // Both modes rasterise at sensing.resolution_m (the lidar mode's raster used to stay at the
  // mapping default, 0.2 m, so the two modes' risk inputs differed in resolution).
  m.visibility.resolution_m = options.resolution_m;
  impl_->visibility = m.visibility;
  if (options.mode == SensingMode::kLidar) {
    impl_->pipeline = std::make_unique<mapping::MappingPipeline>(m);
  }
}

Sensor::~Sensor() = default;
Sensor::Sensor(Sensor&&) noexcept = default;
Sensor& Sensor::operator=(Sensor&&) noexcept = default;

GridGeometry Sensor::fastGeometry(const Position2d& sensor_xy_m) const {
  const double res = impl_->options.resolution_m;
  const int n = static_cast<int>(std::lround(impl_->options.grid_size_m / res));
  GridGeometry g;
  g.resolution_m = res;
  g.width = n;
  g.height = n;
  g.origin_m = Position2d(std::floor((sensor_xy_m.x() - 0.5 * n * res) / res) * res,
                          std::floor((sensor_xy_m.y() - 0.5 * n * res) / res) * res);
  return g;
}

SensingResult Sensor::sense(const WorldShapes& world, const Position3d& sensor_m,
                            const Position2d& ego_xy_m, double yaw_rad) {
  const SensingOptions& o = impl_->options;
  SensingResult out;
  out.agent_detected.assign(world.agents.size(), false);
  const Position2d sensor_xy = sensor_m.head<2>();
  if (o.mode == SensingMode::kFast) {
    for (std::size_t k = 0; k < world.agents.size(); ++k) {
      out.agent_detected[k] = agentInLineOfSight(world.agents[k], world.statics, sensor_xy,
                                                 o.range_m, o.min_block_height_m);
    }
    const GridGeometry g = fastGeometry(sensor_xy);
    std::vector<std::uint8_t> footprint(g.cellCount(), 0);
    for (const ConvexPrism& s : world.statics) {
      if (s.height_m >= o.min_block_height_m) {
        rasterizeConvex(g, s.polygon_m, footprint);
      }
    }
    // Only agents the ego can see enter the raster: computeVisibility marks every footprint cell
    // occupied, seen or not, and the ego must not learn about hidden agents.
    for (std::size_t k = 0; k < world.agents.size(); ++k) {
      if (out.agent_detected[k] && world.agents[k].height_m >= o.min_block_height_m) {
        rasterizeConvex(g, world.agents[k].polygon_m, footprint);
      }
    }
    out.grid = mapping::computeVisibility(g, footprint, sensor_xy, impl_->visibility);
    return out;
  }
  // Lidar mode: every shape is physically there; what the ego learns comes from the returns.
  std::vector<ConvexPrism> all = world.statics;
  all.insert(all.end(), world.agents.begin(), world.agents.end());
  const LidarScan scan = simulateLidar(all, sensor_m, yaw_rad, o.lidar);
  std::vector<int> hits(world.agents.size(), 0);
  for (int h : scan.hit_shape) {
    if (h >= static_cast<int>(world.statics.size())) {
      ++hits[static_cast<std::size_t>(h) - world.statics.size()];
    }
  }
  for (std::size_t k = 0; k < hits.size(); ++k) {
    out.agent_detected[k] = hits[k] >= o.lidar.min_hits_to_detect;
  }
  // Cloud frame: the vehicle frame on the ground under the ego centre (x forward, z up).
  const srq::Pose3d pose = srq::poseFromXyzRpy(ego_xy_m.x(), ego_xy_m.y(), 0.0, 0.0, 0.0, yaw_rad);
  const srq::Pose3d inv = pose.inverse();
  srq::PointCloud cloud;
  cloud.xyz.reserve(scan.points_m.size());
  for (const Position3d& p : scan.points_m) {
    cloud.xyz.emplace_back((inv * p).cast<float>());
  }
  out.lidar_points = cloud.size();
  const Position3d sensor_cloud = inv * sensor_m;
  mapping::MappingFrameResult r = impl_->pipeline->processFrame(cloud, pose, sensor_cloud);
  out.grid = std::move(r.visibility);
  out.grid_vehicle = std::move(r.visibility_vehicle);
  return out;
}

}  // namespace srq::eval

#include "srq/eval/lidar.hpp"

#include <cmath>
#include <numbers>

namespace srq::eval {

LidarScan simulateLidar(const std::vector<ConvexPrism>& prisms, const Position3d& origin_m,
                        double yaw_rad, const LidarOptions& options) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  LidarScan scan;
  const int n_az = static_cast<int>(std::lround(360.0 / options.azimuth_step_deg));
  // Bounding circles of the prisms, to skip most exact tests cheaply.
  std::vector<Position2d> centre(prisms.size());
  std::vector<double> radius(prisms.size(), 0.0);
  for (std::size_t k = 0; k < prisms.size(); ++k) {
    Position2d c = Position2d::Zero();
    for (const Position2d& p : prisms[k].polygon_m) {
      c += p;
    }
    c /= static_cast<double>(prisms[k].polygon_m.size());
    double r = 0.0;
    for (const Position2d& p : prisms[k].polygon_m) {
      r = std::max(r, (p - c).norm());
    }
    centre[k] = c;
    radius[k] = r;
  }
  scan.points_m.reserve(static_cast<std::size_t>(n_az) *
                        static_cast<std::size_t>(options.channels));
  for (int ch = 0; ch < options.channels; ++ch) {
    const double el =
        options.channels == 1
            ? options.min_elevation_deg * kDeg
            : (options.min_elevation_deg + (options.max_elevation_deg - options.min_elevation_deg) *
                                               ch / (options.channels - 1)) *
                  kDeg;
    for (int ia = 0; ia < n_az; ++ia) {
      const double az = yaw_rad + ia * options.azimuth_step_deg * kDeg;
      // Unit direction, so t is the range [m].
      const Position3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double best = options.max_range_m;
      int best_shape = -2;
      if (auto tg = rayGround(origin_m, d); tg && *tg < best) {
        best = *tg;
        best_shape = -1;
      }
      const Vector2d d2 = d.head<2>();
      const double d2n = d2.norm();
      for (std::size_t k = 0; k < prisms.size(); ++k) {
        // Distance from the circle centre to the horizontal ray line, and the ray's horizontal
        // reach before `best`: skip prisms the ray cannot touch.
        const Vector2d oc = centre[k] - origin_m.head<2>();
        if (d2n > 1e-12) {
          const Vector2d u = d2 / d2n;
          const double along = oc.dot(u);
          const double perp = std::abs(u.x() * oc.y() - u.y() * oc.x());
          if (perp > radius[k] || along < -radius[k] || along - radius[k] > best * d2n) {
            continue;
          }
        }
        if (auto t = rayPrism(origin_m, d, prisms[k]); t && *t < best) {
          best = *t;
          best_shape = static_cast<int>(k);
        }
      }
      if (best_shape != -2) {
        scan.points_m.emplace_back(origin_m + best * d);
        scan.hit_shape.push_back(best_shape);
      }
    }
  }
  return scan;
}

}  // namespace srq::eval

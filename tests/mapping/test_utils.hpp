#pragma once
// Shared scene generators for the mapping tests: a simulated 64-beam spinning lidar over a planar
// (possibly sloped) ground with boxes, and small geometry helpers for analytic expectations.

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "srq/base/point_cloud.hpp"

namespace srq::mapping::test {

/// A box standing on the ground: centre [m] (z of the centre), size (length x, width y,
/// height z) [m], yaw about z [rad].
struct SimBox {
  Eigen::Vector3d center_m;
  Eigen::Vector3d size_m;
  double yaw_rad = 0.0;
};

/// Ground z = z0 + slope_x * x + slope_y * y, and boxes.
struct SimScene {
  double ground_z0_m = 0.0;
  double ground_slope_x = 0.0;
  double ground_slope_y = 0.0;
  std::vector<SimBox> boxes;

  double groundZ(double x, double y) const {
    return ground_z0_m + ground_slope_x * x + ground_slope_y * y;
  }
};

/// Ray parameter of the first hit of (o + t d) with an oriented box, or +inf.
inline double rayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SimBox& b) {
  const Eigen::AngleAxisd inv(-b.yaw_rad, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d lo = inv * (o - b.center_m);
  const Eigen::Vector3d ld = inv * d;
  double t0 = 0.0;
  double t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double h = 0.5 * b.size_m[k];
    if (std::abs(ld[k]) < 1e-12) {
      if (std::abs(lo[k]) > h) {
        return std::numeric_limits<double>::infinity();
      }
      continue;
    }
    double ta = (-h - lo[k]) / ld[k];
    double tb = (h - lo[k]) / ld[k];
    if (ta > tb) {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) {
      return std::numeric_limits<double>::infinity();
    }
  }
  return t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}

/// A simulated HDL-64-like spinning lidar at `sensor` (world frame): 64 beams evenly spaced in
/// elevation from -24.9 deg to +2 deg, `azimuth_steps` per turn, returns up to max_range_m. Points
/// are in the world frame (so: cloud pose identity, sensor origin = sensor).
inline PointCloud simulateLidar64(const SimScene& scene, const Eigen::Vector3d& sensor,
                                  int azimuth_steps = 1800, double max_range_m = 120.0) {
  PointCloud cloud;
  const double el_lo = -24.9 * std::numbers::pi / 180.0;
  const double el_hi = 2.0 * std::numbers::pi / 180.0;
  for (int a = 0; a < azimuth_steps; ++a) {
    const double az = 2.0 * std::numbers::pi * a / azimuth_steps;
    for (int e = 0; e < 64; ++e) {
      const double el = el_lo + (el_hi - el_lo) * e / 63.0;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      double t = std::numeric_limits<double>::infinity();
      const double denom = d.z() - scene.ground_slope_x * d.x() - scene.ground_slope_y * d.y();
      if (std::abs(denom) > 1e-12) {
        const double tg = (scene.groundZ(sensor.x(), sensor.y()) - sensor.z()) / denom;
        if (tg > 0.0) {
          t = tg;
        }
      }
      for (const SimBox& b : scene.boxes) {
        t = std::min(t, rayBox(sensor, d, b));
      }
      if (t <= max_range_m) {
        const Eigen::Vector3d p = sensor + t * d;
        cloud.xyz.emplace_back(p.cast<float>());
        cloud.intensity.push_back(0.5F);
      }
    }
  }
  return cloud;
}

/// Corners of a box's footprint (counter-clockwise).
inline std::vector<Eigen::Vector2d> footprintCorners(const SimBox& b) {
  const Eigen::Rotation2Dd r(b.yaw_rad);
  const double hx = 0.5 * b.size_m.x();
  const double hy = 0.5 * b.size_m.y();
  std::vector<Eigen::Vector2d> c;
  for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    c.emplace_back(b.center_m.head<2>() + r * Eigen::Vector2d(sx * hx, sy * hy));
  }
  return c;
}

/// p inside the convex counter-clockwise polygon.
inline bool insideConvex(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i];
    const Eigen::Vector2d b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d e = b - a;
    const Eigen::Vector2d q = p - a;
    if (e.x() * q.y() - e.y() * q.x() < 0.0) {
      return false;
    }
  }
  return true;
}

/// The segment a-b meets the convex counter-clockwise polygon (Cyrus-Beck clipping). The analytic
/// shadow polygon of a convex obstacle seen from a is exactly {b : segment a-b meets it}.
inline bool segmentHitsConvex(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  double t0 = 0.0;
  double t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d p = poly[i];
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - p;
    const Eigen::Vector2d n(-e.y(), e.x());  // inward normal for CCW
    const double num = n.dot(a - p);
    const double den = n.dot(d);
    if (std::abs(den) < 1e-15) {
      if (num < 0.0) {
        return false;
      }
      continue;
    }
    const double t = -num / den;
    if (den > 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) {
      return false;
    }
  }
  return true;
}

/// A fresh empty directory under the system temp dir for one test.
inline std::filesystem::path tempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("srq_mapping_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::string dataDir() { return SRQ_DATA_DIR; }

}  // namespace srq::mapping::test

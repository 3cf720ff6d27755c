#include "srq/base/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "srq/base/errors.hpp"

namespace srq {
namespace {

// Points closer than this are treated as duplicates [m].
constexpr double kDuplicateTolerance_m = 1e-9;

// Menger curvature of three points: 4 * area / (|ab| |bc| |ca|), signed (> 0 for a left turn).
double mengerCurvature(const Position2d& a, const Position2d& b, const Position2d& c) {
  const Vector2d ab = b - a;
  const Vector2d bc = c - b;
  const Vector2d ca = a - c;
  const double denom = ab.norm() * bc.norm() * ca.norm();
  if (denom <= 0.0) {
    return 0.0;
  }
  const double cross = ab.x() * bc.y() - ab.y() * bc.x();  // = 2 * signed area
  return 2.0 * cross / denom;
}

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

Polyline::Polyline(std::vector<Position2d> points) {
  points_.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Position2d& p = points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      throw InvalidArgument("Polyline: point " + std::to_string(i) + " is not finite");
    }
    if (points_.empty() || (p - points_.back()).norm() > kDuplicateTolerance_m) {
      points_.push_back(p);
    }
  }
  if (points_.size() < 2) {
    throw InvalidArgument("Polyline: needs at least 2 distinct points, got " +
                          std::to_string(points_.size()));
  }
  s_.resize(points_.size());
  s_[0] = 0.0;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    s_[i] = s_[i - 1] + (points_[i] - points_[i - 1]).norm();
  }
  vertex_curvature_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i + 1 < points_.size(); ++i) {
    vertex_curvature_[i] = mengerCurvature(points_[i - 1], points_[i], points_[i + 1]);
  }
  if (points_.size() > 2) {
    vertex_curvature_.front() = vertex_curvature_[1];
    vertex_curvature_.back() = vertex_curvature_[points_.size() - 2];
  }
}

std::size_t Polyline::segmentIndex(double s_m) const {
  if (s_m <= 0.0) {
    return 0;
  }
  const auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  const auto idx = static_cast<std::size_t>(std::distance(s_.begin(), it));
  return std::min(idx == 0 ? 0 : idx - 1, points_.size() - 2);
}

Position2d Polyline::pointAt(double s_m) const {
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segmentIndex(s);
  const double seg = s_[i + 1] - s_[i];
  const double t = seg > 0.0 ? (s - s_[i]) / seg : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

Vector2d Polyline::tangentAt(double s_m) const {
  const std::size_t i = segmentIndex(std::clamp(s_m, 0.0, length_m()));
  return (points_[i + 1] - points_[i]).normalized();
}

double Polyline::headingAt(double s_m) const {
  const Vector2d t = tangentAt(s_m);
  return std::atan2(t.y(), t.x());
}

double Polyline::curvatureAt(double s_m) const {
  const double s = std::clamp(s_m, 0.0, length_m());
  const std::size_t i = segmentIndex(s);
  const double seg = s_[i + 1] - s_[i];
  const double t = seg > 0.0 ? (s - s_[i]) / seg : 0.0;
  return (1.0 - t) * vertex_curvature_[i] + t * vertex_curvature_[i + 1];
}

FrenetPoint Polyline::project(const Position2d& p) const {
  double best_dist2 = std::numeric_limits<double>::infinity();
  FrenetPoint best;
  const std::size_t n_seg = points_.size() - 1;
  for (std::size_t i = 0; i < n_seg; ++i) {
    const Position2d& a = points_[i];
    const Vector2d ab = points_[i + 1] - a;
    const double len2 = ab.squaredNorm();
    double t = (p - a).dot(ab) / len2;
    // The first and last segments extend beyond the ends so that s is meaningful there.
    const double t_min = (i == 0) ? -std::numeric_limits<double>::infinity() : 0.0;
    const double t_max = (i + 1 == n_seg) ? std::numeric_limits<double>::infinity() : 1.0;
    t = std::clamp(t, t_min, t_max);
    const Position2d foot = a + t * ab;
    const double dist2 = (p - foot).squaredNorm();
    if (dist2 < best_dist2) {
      best_dist2 = dist2;
      const double len = std::sqrt(len2);
      best.s_m = s_[i] + t * len;
      const Vector2d offset = p - foot;
      const double side = cross2(ab, offset);
      best.d_m = (side >= 0.0 ? 1.0 : -1.0) * offset.norm();
      if (t > 0.0 && t < 1.0) {
        best.d_m = side / len;  // exact perpendicular offset inside the segment
      }
    }
  }
  return best;
}

double Polyline::distanceTo(const Position2d& p) const {
  double best2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const Position2d& a = points_[i];
    const Vector2d ab = points_[i + 1] - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best2 = std::min(best2, (p - (a + t * ab)).squaredNorm());
  }
  return std::sqrt(best2);
}

Polyline Polyline::resampled(double step_m) const {
  if (!(step_m > 0.0) || !std::isfinite(step_m)) {
    throw InvalidArgument("Polyline::resampled: step_m must be > 0, got " + std::to_string(step_m));
  }
  const double len = length_m();
  const auto n = static_cast<std::size_t>(std::floor(len / step_m));
  std::vector<Position2d> out;
  out.reserve(n + 2);
  for (std::size_t k = 0; k <= n; ++k) {
    out.push_back(pointAt(static_cast<double>(k) * step_m));
  }
  // Keep the end point; drop a last sample closer than a tenth of a step to avoid a sliver segment.
  if (len - static_cast<double>(n) * step_m > 0.1 * step_m || out.size() < 2) {
    out.push_back(points_.back());
  } else {
    out.back() = points_.back();
  }
  return Polyline(std::move(out));
}

Polyline Polyline::slice(double s0_m, double s1_m) const {
  const double s0 = std::clamp(s0_m, 0.0, length_m());
  const double s1 = std::clamp(s1_m, 0.0, length_m());
  if (!(s1 > s0)) {
    throw InvalidArgument("Polyline::slice: need s0 < s1 within the polyline");
  }
  std::vector<Position2d> out;
  out.push_back(pointAt(s0));
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (s_[i] > s0 && s_[i] < s1) {
      out.push_back(points_[i]);
    }
  }
  out.push_back(pointAt(s1));
  return Polyline(std::move(out));
}

Polyline Polyline::reversed() const {
  std::vector<Position2d> out(points_.rbegin(), points_.rend());
  return Polyline(std::move(out));
}

}  // namespace srq

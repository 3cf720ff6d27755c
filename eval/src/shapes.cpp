#include "srq/eval/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace srq::eval {
namespace {
double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double signedArea(const std::vector<Position2d>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    a += cross(poly[i], poly[(i + 1) % poly.size()]);
  }
  return 0.5 * a;
}

// Projection interval of a polygon on an axis.
void project(const std::vector<Position2d>& poly, const Vector2d& axis, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const Position2d& p : poly) {
    const double v = p.dot(axis);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}

bool separatedByEdgesOf(const std::vector<Position2d>& a, const std::vector<Position2d>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vector2d e = a[(i + 1) % a.size()] - a[i];
    const Vector2d axis(-e.y(), e.x());
    double alo = 0.0;
    double ahi = 0.0;
    double blo = 0.0;
    double bhi = 0.0;
    project(a, axis, alo, ahi);
    project(b, axis, blo, bhi);
    if (ahi < blo || bhi < alo) {
      return true;
    }
  }
  return false;
}
}  // namespace

std::vector<Position2d> OrientedBox::corners() const {
  const Vector2d f(std::cos(yaw_rad), std::sin(yaw_rad));
  const Vector2d l(-f.y(), f.x());
  const Vector2d hf = 0.5 * length_m * f;
  const Vector2d hl = 0.5 * width_m * l;
  return {center_m - hf - hl, center_m + hf - hl, center_m + hf + hl, center_m - hf + hl};
}

ConvexPrism toPrism(const OrientedBox& box) { return {box.corners(), box.height_m}; }

bool isConvexCcw(const std::vector<Position2d>& polygon) {
  if (polygon.size() < 3 || signedArea(polygon) <= 0.0) {
    return false;
  }
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Position2d& a = polygon[i];
    const Position2d& b = polygon[(i + 1) % polygon.size()];
    const Position2d& c = polygon[(i + 2) % polygon.size()];
    if (cross(b - a, c - b) < -1e-12) {
      return false;
    }
  }
  return true;
}

std::vector<Position2d> toCcw(std::vector<Position2d> polygon) {
  if (signedArea(polygon) < 0.0) {
    std::reverse(polygon.begin(), polygon.end());
  }
  return polygon;
}

bool convexOverlap(const std::vector<Position2d>& a, const std::vector<Position2d>& b) {
  return !separatedByEdgesOf(a, b) && !separatedByEdgesOf(b, a);
}

bool boxesOverlap(const OrientedBox& a, const OrientedBox& b) {
  return convexOverlap(a.corners(), b.corners());
}

bool pointInConvex(const Position2d& p, const std::vector<Position2d>& polygon) {
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Position2d& a = polygon[i];
    const Position2d& b = polygon[(i + 1) % polygon.size()];
    if (cross(b - a, p - a) < 0.0) {
      return false;
    }
  }
  return true;
}

std::optional<ParamInterval> clipLineConvex(const Position2d& p, const Vector2d& d,
                                            const std::vector<Position2d>& polygon) {
  // Cyrus-Beck: the inside of a CCW polygon is the intersection of the left half-planes of its
  // edges, cross(e, x - a) >= 0. Along the line that is num + t den >= 0 for each edge.
  double t_in = -std::numeric_limits<double>::infinity();
  double t_out = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Position2d& a = polygon[i];
    const Vector2d e = polygon[(i + 1) % polygon.size()] - a;
    const double num = cross(e, p - a);
    const double den = cross(e, d);
    if (std::abs(den) < 1e-15) {
      if (num < 0.0) {
        return std::nullopt;  // parallel and outside this edge
      }
      continue;
    }
    const double t = -num / den;
    if (den > 0.0) {
      t_in = std::max(t_in, t);
    } else {
      t_out = std::min(t_out, t);
    }
    if (t_in > t_out) {
      return std::nullopt;
    }
  }
  return ParamInterval{t_in, t_out};
}

bool segmentBlocked(const Position2d& a, const Position2d& b,
                    const std::vector<Position2d>& polygon) {
  const auto iv = clipLineConvex(a, b - a, polygon);
  if (!iv) {
    return false;
  }
  const double lo = std::max(iv->t_in, 0.0);
  const double hi = std::min(iv->t_out, 1.0);
  // A positive-length piece inside the polygon blocks; a single touching point does not.
  return hi - lo > 1e-9;
}

std::optional<double> rayPrism(const Position3d& o, const Position3d& d, const ConvexPrism& prism,
                               double t_min) {
  const auto iv = clipLineConvex(o.head<2>(), d.head<2>(), prism.polygon_m);
  double t_in = 0.0;
  double t_out = 0.0;
  if (iv) {
    t_in = iv->t_in;
    t_out = iv->t_out;
  } else {
    return std::nullopt;
  }
  // Slab 0 <= z <= height.
  if (std::abs(d.z()) < 1e-15) {
    if (o.z() < 0.0 || o.z() > prism.height_m) {
      return std::nullopt;
    }
  } else {
    double z0 = (0.0 - o.z()) / d.z();
    double z1 = (prism.height_m - o.z()) / d.z();
    if (z0 > z1) {
      std::swap(z0, z1);
    }
    t_in = std::max(t_in, z0);
    t_out = std::min(t_out, z1);
  }
  if (t_in > t_out || t_out < t_min) {
    return std::nullopt;
  }
  // A ray starting inside reports its exit? No: a sensor inside a shape sees nothing beyond
  // t_min, so report the entry clamped to t_min.
  return std::max(t_in, t_min);
}

std::optional<double> rayGround(const Position3d& o, const Position3d& d) {
  if (d.z() >= 0.0 || o.z() <= 0.0) {
    return std::nullopt;
  }
  return -o.z() / d.z();
}

}  // namespace srq::eval

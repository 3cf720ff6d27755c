#pragma once
// Helpers shared by the lane loaders (risk/src/lane_io_*.cpp only; not a public header).

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "srq/base/types.hpp"

namespace srq::lane_io_detail {

/// The whole file as text. @throws IoError naming the path if it cannot be read.
std::string readFile(const std::string& path);

/// Centerline and width of a lane from its left and right bound (both in the direction of travel).
struct BoundsGeometry {
  std::vector<Position2d> centerline;
  double width_m = 0.0;
};

/// Resamples both bounds to the same number of points (n = max(2, ceil(longer length / step) + 1),
/// at equal fractions of each bound's arc length), averages corresponding points into the
/// centerline, and sets width_m to the mean distance of each bound's samples to the other bound.
/// @throws ValidationError "<element>: <which> bound has fewer than 2 distinct points" or
///         "... is not finite"; "<element>: left and right bounds coincide" for width < 1 cm;
///         "<element>: bounds ... m long" when resampling would need more than kMaxBoundSamples.
/// Most samples per bound: 10 km at the default 0.5 m step. No real lane is that long, and a bound
/// that is (a node projected from lat/lon thousands of km away, a typo in local_x) would otherwise
/// allocate and loop without bound.
inline constexpr std::size_t kMaxBoundSamples = 20000;

BoundsGeometry centerlineFromBounds(const std::vector<Position2d>& left,
                                    const std::vector<Position2d>& right, double step_m,
                                    const std::string& element);

/// Strict number parsing (whole string, no trailing garbage); false on failure.
bool parseDouble(std::string_view text, double& out);
bool parseInt64(std::string_view text, long long& out);

}  // namespace srq::lane_io_detail

#include "srq/risk/lane_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "lane_io_detail.hpp"
#include "srq/base/errors.hpp"
#include "srq/base/polyline.hpp"

namespace srq {

std::optional<LaneMapFormat> parseLaneMapFormat(std::string_view name) {
  if (name == "yaml") {
    return LaneMapFormat::kYaml;
  }
  if (name == "lanelet2") {
    return LaneMapFormat::kLanelet2;
  }
  if (name == "av2") {
    return LaneMapFormat::kAv2;
  }
  return std::nullopt;
}

std::string_view laneMapFormatName(LaneMapFormat format) {
  switch (format) {
    case LaneMapFormat::kYaml:
      return "yaml";
    case LaneMapFormat::kLanelet2:
      return "lanelet2";
    case LaneMapFormat::kAv2:
      return "av2";
  }
  return "unknown";
}

std::optional<LaneMapFormat> guessLaneMapFormat(std::string_view path) {
  const auto dot = path.rfind('.');
  const auto slash = path.find_last_of("/\\");
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) {
    return std::nullopt;
  }
  std::string ext(path.substr(dot + 1));
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == "yaml" || ext == "yml") {
    return LaneMapFormat::kYaml;
  }
  if (ext == "osm") {
    return LaneMapFormat::kLanelet2;
  }
  if (ext == "json") {
    return LaneMapFormat::kAv2;
  }
  return std::nullopt;
}

LaneMap loadLaneMap(const std::string& path, LaneMapFormat format, const Lanelet2Options& lanelet2,
                    const Av2Options& av2, LaneMapLoadReport* report) {
  switch (format) {
    case LaneMapFormat::kYaml:
      return loadLaneMapYaml(path);
    case LaneMapFormat::kLanelet2:
      return loadLanelet2Osm(path, lanelet2, report);
    case LaneMapFormat::kAv2:
      return loadAv2MapJson(path, av2, report);
  }
  throw InvalidArgument("loadLaneMap: unknown format");
}

namespace lane_io_detail {

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError(path + ": cannot open file");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    throw IoError(path + ": read error");
  }
  return ss.str();
}

bool parseDouble(std::string_view text, double& out) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())) != 0) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())) != 0) {
    text.remove_suffix(1);
  }
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
  }
  if (text.empty()) {
    return false;
  }
  const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

bool parseInt64(std::string_view text, long long& out) {
  if (text.empty()) {
    return false;
  }
  const auto res = std::from_chars(text.data(), text.data() + text.size(), out);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

namespace {

// Bounds closer than this on average are "coincident" [m]: no real lane is 1 cm wide.
constexpr double kMinWidth_m = 0.01;

Polyline boundPolyline(const std::vector<Position2d>& pts, const char* which,
                       const std::string& element) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].x()) || !std::isfinite(pts[i].y())) {
      throw ValidationError(element + ": " + which + " bound point " + std::to_string(i) +
                            " is not finite");
    }
  }
  try {
    return Polyline(pts);
  } catch (const InvalidArgument&) {
    throw ValidationError(element + ": " + which + " bound has fewer than 2 distinct points");
  }
}

}  // namespace

BoundsGeometry centerlineFromBounds(const std::vector<Position2d>& left,
                                    const std::vector<Position2d>& right, double step_m,
                                    const std::string& element) {
  const Polyline l = boundPolyline(left, "left", element);
  const Polyline r = boundPolyline(right, "right", element);
  const double longer = std::max(l.length_m(), r.length_m());
  if (!(longer / step_m <= static_cast<double>(kMaxBoundSamples))) {
    throw ValidationError(element + ": bounds " + std::to_string(l.length_m()) + " m and " +
                          std::to_string(r.length_m()) + " m long need more than " +
                          std::to_string(kMaxBoundSamples) + " samples at " +
                          std::to_string(step_m) + " m (a node far from the others?)");
  }
  const auto n = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(longer / step_m)) + 1);
  BoundsGeometry out;
  out.centerline.reserve(n);
  std::vector<Position2d> ls(n);
  std::vector<Position2d> rs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(n - 1);
    ls[i] = l.pointAt(f * l.length_m());
    rs[i] = r.pointAt(f * r.length_m());
    out.centerline.emplace_back(0.5 * (ls[i] + rs[i]));
  }
  // Point-to-polyline distances (not pairwise distances) so that bounds of different lengths at a
  // curve still give the perpendicular width.
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += r.distanceTo(ls[i]) + l.distanceTo(rs[i]);
  }
  out.width_m = sum / (2.0 * static_cast<double>(n));
  if (!(out.width_m >= kMinWidth_m)) {
    throw ValidationError(element + ": left and right bounds coincide (mean width " +
                          std::to_string(out.width_m) + " m)");
  }
  return out;
}

}  // namespace lane_io_detail
}  // namespace srq

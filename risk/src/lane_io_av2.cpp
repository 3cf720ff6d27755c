// Argoverse 2 map JSON loader (nlohmann_json). See loadAv2MapJson in srq/risk/lane_io.hpp.
#include <cmath>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "lane_io_detail.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"

namespace srq {
namespace {

using nlohmann::json;

std::vector<Position2d> boundary(const json& seg, const char* key, const std::string& element) {
  const auto it = seg.find(key);
  if (it == seg.end() || !it->is_array()) {
    throw ValidationError(element + ": missing or non-list '" + key + "'");
  }
  std::vector<Position2d> pts;
  pts.reserve(it->size());
  for (std::size_t i = 0; i < it->size(); ++i) {
    const json& p = (*it)[i];
    const std::string where = element + ": " + key + "[" + std::to_string(i) + "]";
    if (!p.is_object()) {
      throw ValidationError(where + " is not an object with x, y");
    }
    const auto x = p.find("x");
    const auto y = p.find("y");
    if (x == p.end() || y == p.end() || !x->is_number() || !y->is_number()) {
      throw ValidationError(where + ": x and y must be numbers");
    }
    const Position2d q(x->get<double>(), y->get<double>());
    if (!std::isfinite(q.x()) || !std::isfinite(q.y())) {
      throw ValidationError(where + " is not finite");
    }
    pts.push_back(q);
  }
  return pts;
}

std::vector<LaneId> links(const json& seg, const char* key, const std::string& element) {
  std::vector<LaneId> ids;
  const auto it = seg.find(key);
  if (it == seg.end() || it->is_null()) {
    return ids;
  }
  if (!it->is_array()) {
    throw ValidationError(element + ": '" + key + "' must be a list of ids");
  }
  for (const json& v : *it) {
    if (!v.is_number_integer()) {
      throw ValidationError(element + ": '" + key + "' holds a non-integer id " + v.dump());
    }
    ids.push_back(v.get<LaneId>());
  }
  return ids;
}

}  // namespace

std::optional<FieldError> Av2Options::Validate() const {
  if (!(resample_step_m > 0.0) || !std::isfinite(resample_step_m)) {
    return FieldError{"resample_step_m", "must be > 0"};
  }
  if (!(default_speed_limit_mps > 0.0) || !std::isfinite(default_speed_limit_mps)) {
    return FieldError{"default_speed_limit_mps", "must be > 0"};
  }
  return std::nullopt;
}

LaneMap loadAv2MapJson(const std::string& path, const Av2Options& options,
                       LaneMapLoadReport* report) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("loadAv2MapJson: invalid options: " + why);
  }
  const std::string text = lane_io_detail::readFile(path);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error for bad syntax, out_of_range for a number beyond double (1e400).
    throw ParseError(path + ": not valid JSON: " + e.what());
  }
  if (!root.is_object() || !root.contains("lane_segments")) {
    throw ValidationError(path + ": no 'lane_segments' object (not an AV2 map)");
  }
  const json& segs = root["lane_segments"];
  if (!segs.is_object() && !segs.is_array()) {
    throw ValidationError(path + ": 'lane_segments' must be an object or a list");
  }

  std::vector<Lane> lanes;
  lanes.reserve(segs.size());
  std::size_t index = 0;
  // Archives store lane_segments as {"<id>": {...}}; a list of segments is accepted too.
  for (const auto& item : segs.items()) {
    const json& seg = item.value();
    std::string element = path + ": lane_segments[" +
                          (segs.is_object() ? "\"" + item.key() + "\"" : std::to_string(index)) +
                          "]";
    ++index;
    if (!seg.is_object()) {
      throw ValidationError(element + " is not an object");
    }
    const auto id_it = seg.find("id");
    if (id_it == seg.end() || !id_it->is_number_integer()) {
      throw ValidationError(element + ": missing or non-integer 'id'");
    }
    Lane lane;
    lane.id = id_it->get<LaneId>();
    element = path + ": lane segment " + std::to_string(lane.id);
    if (segs.is_object() && item.key() != std::to_string(lane.id)) {
      throw ValidationError(element + ": stored under key \"" + item.key() + "\"");
    }
    const auto geom = lane_io_detail::centerlineFromBounds(
        boundary(seg, "left_lane_boundary", element), boundary(seg, "right_lane_boundary", element),
        options.resample_step_m, element);
    try {
      lane.centerline = Polyline(geom.centerline);
    } catch (const InvalidArgument&) {
      throw ValidationError(element + ": centerline has fewer than 2 distinct points");
    }
    lane.width_m = geom.width_m;
    lane.speed_limit_mps = options.default_speed_limit_mps;
    if (const auto it = seg.find("is_intersection"); it != seg.end() && !it->is_null()) {
      if (!it->is_boolean()) {
        throw ValidationError(element + ": 'is_intersection' must be true or false");
      }
      lane.is_intersection = it->get<bool>();
    }
    lane.successors = links(seg, "successors", element);
    lane.predecessors = links(seg, "predecessors", element);
    lanes.push_back(std::move(lane));
  }

  // Cropped archives: links leaving the file are dropped (and counted) or rejected, per options.
  std::unordered_set<LaneId> ids;
  for (const Lane& lane : lanes) {
    ids.insert(lane.id);
  }
  std::size_t dropped = 0;
  const auto prune = [&](Lane& lane, std::vector<LaneId>& list, const char* what) {
    std::vector<LaneId> kept;
    for (LaneId other : list) {
      if (ids.contains(other)) {
        kept.push_back(other);
      } else if (options.drop_dangling_links) {
        ++dropped;
      } else {
        throw ValidationError(path + ": lane segment " + std::to_string(lane.id) + ": " + what +
                              " " + std::to_string(other) +
                              " is not in the file (drop_dangling_links is false)");
      }
    }
    list = std::move(kept);
  };
  for (Lane& lane : lanes) {
    prune(lane, lane.successors, "successor");
    prune(lane, lane.predecessors, "predecessor");
  }
  if (report != nullptr) {
    report->skipped_lanelets = 0;
    report->dropped_dangling_links = dropped;
  }
  return LaneMap(std::move(lanes), path);
}

}  // namespace srq

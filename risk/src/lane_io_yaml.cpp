// srq's own YAML lane file: reader and writer (schema in srq/risk/lane_io.hpp). yaml-cpp is used
// directly here because a lane file is data, not configuration; it never reaches a public header.
#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

#include "lane_io_detail.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"

namespace srq {
namespace {

constexpr int kSchemaVersion = 1;

// Reads a scalar of type T; a wrong type is a ValidationError naming the element and key.
template <typename T>
T scalar(const YAML::Node& node, const std::string& element, const std::string& key) {
  if (!node.IsScalar()) {
    throw ValidationError(element + ": " + key + " must be a scalar");
  }
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw ValidationError(element + ": " + key + " has the wrong type ('" + node.Scalar() + "')");
  }
}

void rejectUnknownKeys(const YAML::Node& map, const std::set<std::string>& known,
                       const std::string& element) {
  for (const auto& kv : map) {
    // A key may be a null, a sequence or a map (e.g. "!tag:" or "? [a]"): not a key of this format.
    if (!kv.first.IsScalar()) {
      throw ValidationError(element + ": a key that is not a plain name");
    }
    const auto key = kv.first.Scalar();
    if (!known.contains(key)) {
      throw ValidationError(element + ": unknown key '" + key + "'");
    }
  }
}

std::vector<LaneId> idList(const YAML::Node& node, const std::string& element,
                           const std::string& key) {
  std::vector<LaneId> ids;
  if (!node || node.IsNull()) {
    return ids;
  }
  if (!node.IsSequence()) {
    throw ValidationError(element + ": " + key + " must be a list of lane ids");
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    ids.push_back(scalar<LaneId>(node[i], element, key + "[" + std::to_string(i) + "]"));
  }
  return ids;
}

Lane readLane(const YAML::Node& node, std::size_t index, const std::string& path) {
  std::string element = path + ": lanes[" + std::to_string(index) + "]";
  if (!node.IsMap()) {
    throw ValidationError(element + ": must be a map");
  }
  if (!node["id"]) {
    throw ValidationError(element + ": missing key 'id'");
  }
  Lane lane;
  lane.id = scalar<LaneId>(node["id"], element, "id");
  element = path + ": lane " + std::to_string(lane.id);
  rejectUnknownKeys(node,
                    {"id", "centerline", "width_m", "speed_limit_mps", "successors", "predecessors",
                     "is_intersection"},
                    element);

  const YAML::Node cl = node["centerline"];
  if (!cl) {
    throw ValidationError(element + ": missing key 'centerline'");
  }
  if (!cl.IsSequence()) {
    throw ValidationError(element + ": centerline must be a list of [x, y] points");
  }
  std::vector<Position2d> pts;
  for (std::size_t i = 0; i < cl.size(); ++i) {
    const std::string key = "centerline[" + std::to_string(i) + "]";
    if (!cl[i].IsSequence() || cl[i].size() != 2) {
      throw ValidationError(element + ": " + key + " must be [x, y]");
    }
    const Position2d p(scalar<double>(cl[i][0], element, key),
                       scalar<double>(cl[i][1], element, key));
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      throw ValidationError(element + ": " + key + " is not finite");
    }
    pts.push_back(p);
  }
  try {
    lane.centerline = Polyline(std::move(pts));
  } catch (const InvalidArgument&) {
    throw ValidationError(element + ": centerline has fewer than 2 distinct points");
  }

  if (!node["width_m"]) {
    throw ValidationError(element + ": missing key 'width_m'");
  }
  lane.width_m = scalar<double>(node["width_m"], element, "width_m");
  if (!std::isfinite(lane.width_m) || lane.width_m <= 0.0) {
    throw ValidationError(element + ": width_m must be > 0, got " + node["width_m"].Scalar());
  }
  if (node["speed_limit_mps"]) {
    lane.speed_limit_mps = scalar<double>(node["speed_limit_mps"], element, "speed_limit_mps");
    if (!std::isfinite(lane.speed_limit_mps) || lane.speed_limit_mps <= 0.0) {
      throw ValidationError(element + ": speed_limit_mps must be > 0");
    }
  }
  if (node["is_intersection"]) {
    lane.is_intersection = scalar<bool>(node["is_intersection"], element, "is_intersection");
  }
  lane.successors = idList(node["successors"], element, "successors");
  lane.predecessors = idList(node["predecessors"], element, "predecessors");
  return lane;
}

// Shortest decimal that reads back to the same double (C++17 to_chars round-trip guarantee).
std::string exact(double v) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return {buf.data(), res.ptr};
}

void writeIds(std::ostream& out, const char* key, const std::vector<LaneId>& ids) {
  out << "    " << key << ": [";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    out << (i == 0 ? "" : ", ") << ids[i];
  }
  out << "]\n";
}

}  // namespace

LaneMap loadLaneMapYaml(const std::string& path) {
  const std::string text = lane_io_detail::readFile(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ParseError(path + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) {
    throw ParseError(path + ": expected a YAML map with keys 'version' and 'lanes'");
  }
  rejectUnknownKeys(root, {"version", "description", "lanes"}, path);
  if (!root["version"]) {
    throw ValidationError(path + ": missing key 'version'");
  }
  const int version = scalar<int>(root["version"], path, "version");
  if (version != kSchemaVersion) {
    throw ValidationError(path + ": version " + std::to_string(version) +
                          " is not supported (only " + std::to_string(kSchemaVersion) + ")");
  }
  const YAML::Node lanes_node = root["lanes"];
  if (!lanes_node || !lanes_node.IsSequence()) {
    throw ValidationError(path + ": 'lanes' must be a list");
  }
  std::vector<Lane> lanes;
  lanes.reserve(lanes_node.size());
  for (std::size_t i = 0; i < lanes_node.size(); ++i) {
    lanes.push_back(readLane(lanes_node[i], i, path));
  }
  return LaneMap(std::move(lanes), path);
}

void writeLaneMapYaml(const LaneMap& map, const std::string& path) {
  std::ofstream out(path);
  if (!out) {
    throw IoError(path + ": cannot open file for writing");
  }
  out << "# srq lane map (schema: data/lanes/README.md). Map frame [m].\n";
  out << "version: " << kSchemaVersion << "\n";
  out << "lanes:\n";
  for (const Lane& lane : map.lanes()) {
    out << "  - id: " << lane.id << "\n";
    out << "    width_m: " << exact(lane.width_m) << "\n";
    out << "    speed_limit_mps: " << exact(lane.speed_limit_mps) << "\n";
    out << "    is_intersection: " << (lane.is_intersection ? "true" : "false") << "\n";
    writeIds(out, "successors", lane.successors);
    writeIds(out, "predecessors", lane.predecessors);
    out << "    centerline:\n";
    for (const Position2d& p : lane.centerline.points()) {
      out << "      - [" << exact(p.x()) << ", " << exact(p.y()) << "]\n";
    }
  }
  out.flush();
  if (!out) {
    throw IoError(path + ": write failed");
  }
}

}  // namespace srq

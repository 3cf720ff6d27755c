// Lanelet2 OSM loader (pugixml). See loadLanelet2Osm in srq/risk/lane_io.hpp for the rules.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <pugixml.hpp>
#include <unordered_map>

#include "lane_io_detail.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"

namespace srq {
namespace {

using lane_io_detail::parseDouble;
using lane_io_detail::parseInt64;

// Two bound end points within this distance are the same point when their node ids differ [m].
constexpr double kSharedPointTolerance_m = 0.01;

struct Node {
  Position2d p;
};

struct Way {
  std::vector<long long> node_ids;
};

// A bound as used by a lanelet: node ids and positions, oriented in the direction of travel.
struct Bound {
  std::vector<long long> ids;
  std::vector<Position2d> pts;
  void reverse() {
    std::reverse(ids.begin(), ids.end());
    std::reverse(pts.begin(), pts.end());
  }
};

long long requireId(const pugi::xml_node& elem, const std::string& path, const char* kind,
                    std::size_t index) {
  const pugi::xml_attribute attr = elem.attribute("id");
  long long id = 0;
  if (!attr || !parseInt64(attr.value(), id)) {
    throw ValidationError(path + ": " + kind + " #" + std::to_string(index) +
                          " (file order) has a missing or non-integer id");
  }
  return id;
}

std::string tag(const pugi::xml_node& elem, const char* key) {
  for (const pugi::xml_node t : elem.children("tag")) {
    if (std::string_view(t.attribute("k").value()) == key) {
      return t.attribute("v").value();
    }
  }
  return {};
}

bool hasTag(const pugi::xml_node& elem, const char* key) {
  const auto tags = elem.children("tag");
  return std::any_of(tags.begin(), tags.end(), [key](const pugi::xml_node& t) {
    return std::string_view(t.attribute("k").value()) == key;
  });
}

double tagNumber(const pugi::xml_node& elem, const char* key, const std::string& element) {
  double v = 0.0;
  if (!parseDouble(tag(elem, key), v) || !std::isfinite(v)) {
    throw ValidationError(element + ": tag " + key + "='" + tag(elem, key) +
                          "' is not a finite number");
  }
  return v;
}

// Signed distance of p from the polyline through pts (> 0 left), using the closest segment.
double signedDistance(const std::vector<Position2d>& pts, const Position2d& p) {
  double best = std::numeric_limits<double>::infinity();
  double sign = 1.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vector2d ab = pts[i + 1] - pts[i];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - pts[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vector2d off = p - (pts[i] + t * ab);
    if (off.norm() < best) {
      best = off.norm();
      sign = (ab.x() * off.y() - ab.y() * off.x()) >= 0.0 ? 1.0 : -1.0;
    }
  }
  return sign * best;
}

Position2d middlePoint(const std::vector<Position2d>& pts) {
  return pts.size() > 2 ? pts[pts.size() / 2] : 0.5 * (pts.front() + pts.back());
}

// Lanelet2 speed_limit tag: a number in km/h, or with an explicit unit.
double parseSpeedLimit(const std::string& text, const std::string& element) {
  std::string_view s = text;
  double factor = 1.0 / 3.6;
  const auto endsWith = [&s](std::string_view suffix) {
    if (s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix) {
      s.remove_suffix(suffix.size());
      return true;
    }
    return false;
  };
  if (endsWith("km/h") || endsWith("kmh") || endsWith("kph")) {
    factor = 1.0 / 3.6;
  } else if (endsWith("mph")) {
    factor = 0.44704;
  } else if (endsWith("m/s") || endsWith("mps")) {
    factor = 1.0;
  }
  double v = 0.0;
  if (!parseDouble(s, v) || !std::isfinite(v) || v <= 0.0) {
    throw ValidationError(element + ": speed_limit '" + text + "' is not a positive speed");
  }
  return v * factor;
}

}  // namespace

std::optional<FieldError> Lanelet2Options::Validate() const {
  if (!(std::abs(origin_lat_deg) < 85.0)) {
    return FieldError{"origin_lat_deg", "must lie in (-85, 85) deg"};
  }
  if (!(std::abs(origin_lon_deg) <= 180.0)) {
    return FieldError{"origin_lon_deg", "must lie in [-180, 180] deg"};
  }
  if (!(resample_step_m > 0.0) || !std::isfinite(resample_step_m)) {
    return FieldError{"resample_step_m", "must be > 0"};
  }
  if (!(default_speed_limit_mps > 0.0) || !std::isfinite(default_speed_limit_mps)) {
    return FieldError{"default_speed_limit_mps", "must be > 0"};
  }
  if (road_subtypes.empty()) {
    return FieldError{"road_subtypes", "must not be empty"};
  }
  return std::nullopt;
}

Position2d projectLocalTransverseMercator(double lat_deg, double lon_deg, double origin_lat_deg,
                                          double origin_lon_deg) {
  // WGS84 ellipsoid; transverse Mercator forward series of Snyder (1987) eqs. 8-9, 8-10, with
  // k0 = 1 and the central meridian through the origin.
  constexpr double a = 6378137.0;
  constexpr double f = 1.0 / 298.257223563;
  constexpr double e2 = f * (2.0 - f);
  constexpr double ep2 = e2 / (1.0 - e2);
  constexpr double deg = std::numbers::pi / 180.0;
  const auto meridianArc = [](double phi) {
    const double e4 = e2 * e2;
    const double e6 = e4 * e2;
    return a * ((1.0 - e2 / 4.0 - 3.0 * e4 / 64.0 - 5.0 * e6 / 256.0) * phi -
                (3.0 * e2 / 8.0 + 3.0 * e4 / 32.0 + 45.0 * e6 / 1024.0) * std::sin(2.0 * phi) +
                (15.0 * e4 / 256.0 + 45.0 * e6 / 1024.0) * std::sin(4.0 * phi) -
                (35.0 * e6 / 3072.0) * std::sin(6.0 * phi));
  };
  const double phi = lat_deg * deg;
  const double sin_phi = std::sin(phi);
  const double cos_phi = std::cos(phi);
  const double tan_phi = std::tan(phi);
  const double n = a / std::sqrt(1.0 - e2 * sin_phi * sin_phi);
  const double t = tan_phi * tan_phi;
  const double c = ep2 * cos_phi * cos_phi;
  const double big_a = (lon_deg - origin_lon_deg) * deg * cos_phi;
  const double a2 = big_a * big_a;
  const double x = n * (big_a + (1.0 - t + c) * a2 * big_a / 6.0 +
                        (5.0 - 18.0 * t + t * t + 72.0 * c - 58.0 * ep2) * a2 * a2 * big_a / 120.0);
  const double y = meridianArc(phi) - meridianArc(origin_lat_deg * deg) +
                   n * tan_phi *
                       (a2 / 2.0 + (5.0 - t + 9.0 * c + 4.0 * c * c) * a2 * a2 / 24.0 +
                        (61.0 - 58.0 * t + t * t + 600.0 * c - 330.0 * ep2) * a2 * a2 * a2 / 720.0);
  return {x, y};
}

namespace {

using NodeTable = std::unordered_map<long long, Node>;
using WayTable = std::unordered_map<long long, Way>;

/// One <node>: its local_x / local_y tags, else its lat / lon projected about the origin.
Position2d nodePosition(const pugi::xml_node& n, const std::string& element,
                        const Lanelet2Options& options) {
  const bool has_x = hasTag(n, "local_x");
  const bool has_y = hasTag(n, "local_y");
  if (has_x != has_y) {
    throw ValidationError(element + ": has only one of local_x / local_y");
  }
  if (has_x) {
    return {tagNumber(n, "local_x", element), tagNumber(n, "local_y", element)};
  }
  double lat = 0.0;
  double lon = 0.0;
  if (!parseDouble(n.attribute("lat").value(), lat) || !std::isfinite(lat) ||
      std::abs(lat) > 90.0) {
    throw ValidationError(element + ": lat='" + n.attribute("lat").value() +
                          "' is not a finite latitude");
  }
  if (!parseDouble(n.attribute("lon").value(), lon) || !std::isfinite(lon) ||
      std::abs(lon) > 180.0) {
    throw ValidationError(element + ": lon='" + n.attribute("lon").value() +
                          "' is not a finite longitude");
  }
  return projectLocalTransverseMercator(lat, lon, options.origin_lat_deg, options.origin_lon_deg);
}

NodeTable readNodes(const pugi::xml_node& osm, const std::string& path,
                    const Lanelet2Options& options) {
  NodeTable nodes;
  std::size_t index = 0;
  for (const pugi::xml_node n : osm.children("node")) {
    const long long id = requireId(n, path, "node", index++);
    const std::string element = path + ": node " + std::to_string(id);
    Node node;
    node.p = nodePosition(n, element, options);
    if (!nodes.emplace(id, node).second) {
      throw ValidationError(element + ": duplicate node id");
    }
  }
  return nodes;
}

WayTable readWays(const pugi::xml_node& osm, const std::string& path) {
  WayTable ways;
  std::size_t index = 0;
  for (const pugi::xml_node w : osm.children("way")) {
    const long long id = requireId(w, path, "way", index++);
    Way way;
    for (const pugi::xml_node nd : w.children("nd")) {
      long long ref = 0;
      if (!parseInt64(nd.attribute("ref").value(), ref)) {
        throw ValidationError(path + ": way " + std::to_string(id) +
                              ": <nd> with a missing or non-integer ref");
      }
      way.node_ids.push_back(ref);
    }
    if (!ways.emplace(id, std::move(way)).second) {
      throw ValidationError(path + ": way " + std::to_string(id) + ": duplicate way id");
    }
  }
  return ways;
}

/// The id of the one way member of a lanelet relation with the given role.
long long boundWayId(const pugi::xml_node& rel, const char* role, const std::string& element) {
  long long way_id = 0;
  int found = 0;
  for (const pugi::xml_node m : rel.children("member")) {
    if (std::string_view(m.attribute("role").value()) == role) {
      ++found;
      if (std::string_view(m.attribute("type").value()) != "way" ||
          !parseInt64(m.attribute("ref").value(), way_id)) {
        throw ValidationError(element + ": " + role + " member is not a way with an integer ref");
      }
    }
  }
  if (found != 1) {
    throw ValidationError(element + ": needs exactly one '" + role + "' way, has " +
                          std::to_string(found));
  }
  return way_id;
}

/// A lanelet after reading: its lane and its bounds, oriented in the direction of travel.
struct Built {
  Lane lane;
  Bound left;
  Bound right;
};

/// The lanelets of an OSM file with their nodes and ways.
class LaneletReader {
 public:
  LaneletReader(const pugi::xml_node& osm, const std::string& path, const Lanelet2Options& options)
      : path_(path),
        options_(options),
        nodes_(readNodes(osm, path, options)),
        ways_(readWays(osm, path)) {}

  /// Lanelets of the road subtypes, in file order; *skipped counts the others.
  std::vector<Built> readLanelets(const pugi::xml_node& osm, std::size_t* skipped) const {
    std::vector<Built> built;
    std::size_t index = 0;
    for (const pugi::xml_node rel : osm.children("relation")) {
      const std::size_t rel_index = index++;
      if (tag(rel, "type") != "lanelet") {
        continue;
      }
      const long long id = requireId(rel, path_, "relation", rel_index);
      const std::string subtype = hasTag(rel, "subtype") ? tag(rel, "subtype") : "road";
      if (std::find(options_.road_subtypes.begin(), options_.road_subtypes.end(), subtype) ==
          options_.road_subtypes.end()) {
        ++*skipped;
        continue;
      }
      built.push_back(buildLanelet(rel, id));
    }
    return built;
  }

 private:
  /// The bound of a lanelet with the given role, resolved to node positions.
  Bound bound(const pugi::xml_node& rel, const char* role, const std::string& element) const {
    const long long way_id = boundWayId(rel, role, element);
    const auto it = ways_.find(way_id);
    if (it == ways_.end()) {
      throw ValidationError(element + ": " + role + " way " + std::to_string(way_id) +
                            " is not in the file");
    }
    Bound b;
    for (long long nid : it->second.node_ids) {
      const auto nit = nodes_.find(nid);
      if (nit == nodes_.end()) {
        throw ValidationError(element + ": " + role + " way " + std::to_string(way_id) + ": node " +
                              std::to_string(nid) + " is not in the file");
      }
      b.ids.push_back(nid);
      b.pts.push_back(nit->second.p);
    }
    if (b.pts.size() < 2) {
      throw ValidationError(element + ": " + role + " way " + std::to_string(way_id) +
                            " has fewer than 2 nodes");
    }
    return b;
  }

  Built buildLanelet(const pugi::xml_node& rel, long long id) const {
    const std::string element = path_ + ": lanelet " + std::to_string(id);
    Bound left = bound(rel, "left", element);
    Bound right = bound(rel, "right", element);
    // Orient each bound so the other one lies on its correct side (Lanelet2's own rule, in
    // geometry::align): the right bound's middle right of the left bound, and vice versa.
    if (signedDistance(left.pts, middlePoint(right.pts)) > 0.0) {
      left.reverse();
    }
    if (signedDistance(right.pts, middlePoint(left.pts)) < 0.0) {
      right.reverse();
    }
    const auto geom = lane_io_detail::centerlineFromBounds(left.pts, right.pts,
                                                           options_.resample_step_m, element);
    Built b;
    b.lane.id = id;
    try {
      b.lane.centerline = Polyline(geom.centerline);
    } catch (const InvalidArgument&) {
      throw ValidationError(element + ": centerline has fewer than 2 distinct points");
    }
    b.lane.width_m = geom.width_m;
    b.lane.speed_limit_mps = hasTag(rel, "speed_limit")
                                 ? parseSpeedLimit(tag(rel, "speed_limit"), element)
                                 : options_.default_speed_limit_mps;
    b.left = std::move(left);
    b.right = std::move(right);
    return b;
  }

  const std::string& path_;
  const Lanelet2Options& options_;
  NodeTable nodes_;
  WayTable ways_;
};

/// Successors from shared end points: A -> B when both of A's bound ends are B's bound starts.
void linkSuccessors(std::vector<Built>& built) {
  const auto same = [](long long id_a, const Position2d& a, long long id_b, const Position2d& b) {
    return id_a == id_b || (a - b).norm() <= kSharedPointTolerance_m;
  };
  for (Built& a : built) {
    for (const Built& b : built) {
      if (&a == &b) {
        continue;
      }
      if (same(a.left.ids.back(), a.left.pts.back(), b.left.ids.front(), b.left.pts.front()) &&
          same(a.right.ids.back(), a.right.pts.back(), b.right.ids.front(), b.right.pts.front())) {
        a.lane.successors.push_back(b.lane.id);
      }
    }
  }
}

}  // namespace

LaneMap loadLanelet2Osm(const std::string& path, const Lanelet2Options& options,
                        LaneMapLoadReport* report) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("loadLanelet2Osm: invalid options: " + why);
  }
  const std::string text = lane_io_detail::readFile(path);
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_buffer(text.data(), text.size());
  if (!res) {
    throw ParseError(path + ": not valid XML at byte " + std::to_string(res.offset) + ": " +
                     res.description());
  }
  const pugi::xml_node osm = doc.child("osm");
  if (!osm) {
    throw ParseError(path + ": no <osm> root element");
  }
  std::size_t skipped = 0;
  std::vector<Built> built = LaneletReader(osm, path, options).readLanelets(osm, &skipped);
  linkSuccessors(built);
  std::vector<Lane> lanes;
  lanes.reserve(built.size());
  for (Built& b : built) {
    lanes.push_back(std::move(b.lane));
  }
  if (report != nullptr) {
    report->skipped_lanelets = skipped;
    report->dropped_dangling_links = 0;
  }
  return LaneMap(std::move(lanes), path);
}

}  // namespace srq

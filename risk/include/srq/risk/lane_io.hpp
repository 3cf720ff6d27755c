#pragma once
// Lane map loaders and the YAML writer: srq's own YAML lane file, Lanelet2 OSM and
// Argoverse 2 map JSON, all producing the same plain-value LaneMap. The parsers (yaml-cpp,
// pugixml, nlohmann_json) stay inside risk/src; this header only needs the standard library.
//
// Every loader throws
//   - IoError          when the file cannot be opened,
//   - ParseError       when it is not valid YAML / XML / JSON (truncated, bad syntax),
//   - ValidationError  when it parses but its content is wrong: missing or duplicate ids,
//                      dangling successors, fewer than 2 distinct points, width <= 0, NaN or
//                      infinite coordinates, references to missing nodes/ways.
// and the message always starts with the file path and names the element, for example
//   "maps/a.osm: lanelet 4711: left way 42 is not in the file" or
//   "lanes.yaml: lane 3: successor 9 is not in the map".
//
// ---------------------------------------------------------------------------------------------
// srq YAML lane schema, version 1 (also in data/lanes/README.md, example
// data/lanes/t_junction.yaml)
//
//   version: 1                 # required; the schema version (only 1 exists)
//   description: "free text"   # optional
//   lanes:                     # required; a list of lanes
//     - id: 1                  # required; integer, unique in the file
//       centerline: [[x, y], [x, y], ...]
//                              # required; map frame [m], in the direction of travel, >= 2
//                              # distinct finite points
//       width_m: 3.5           # required; [m] bound-to-bound width, > 0
//       speed_limit_mps: 13.89 # optional; [m/s] road speed limit, > 0 (default 13.89 = 50 km/h)
//       successors: [2, 3]     # optional; ids of lanes that continue this one (default [])
//       predecessors: []       # optional; ids of lanes this one continues (default []);
//                              # links are made mutual on load, so listing one side is enough
//       is_intersection: false # optional; lane lies inside an intersection (default false)
//
// Unknown keys at any level are a ValidationError naming the key (a misspelled `widht_m` must not
// silently fall back to a default).
// ---------------------------------------------------------------------------------------------

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/risk/lane_map.hpp"

namespace srq {

/// The lane map file formats srq reads.
enum class LaneMapFormat { kYaml, kLanelet2, kAv2 };

/// "yaml", "lanelet2" or "av2" (exact, lower case); nullopt otherwise.
std::optional<LaneMapFormat> parseLaneMapFormat(std::string_view name);
/// The canonical name of a format ("yaml", "lanelet2", "av2").
std::string_view laneMapFormatName(LaneMapFormat format);
/// Guess from the file extension: .yaml/.yml -> kYaml, .osm -> kLanelet2, .json -> kAv2
/// (case-insensitive); nullopt for anything else.
std::optional<LaneMapFormat> guessLaneMapFormat(std::string_view path);

/// What a loader dropped or skipped on purpose (everything else is an error).
struct LaneMapLoadReport {
  /// Lanelets skipped because their subtype is not a road subtype (Lanelet2 only).
  std::size_t skipped_lanelets = 0;
  /// Successor/predecessor links to ids not in the file that were dropped (AV2 only).
  std::size_t dropped_dangling_links = 0;
};

/// Options of the Lanelet2 OSM loader.
///
/// Projection: nodes without `local_x`/`local_y` tags are projected from WGS84 lat/lon with a
/// local transverse Mercator projection whose central meridian is origin_lon_deg, scale factor 1
/// and false easting/northing chosen so the origin maps to (0, 0); x points east and y north at the
/// origin. The series (Snyder 1987, "Map Projections: A Working Manual", eqs. 8-9 to 8-10) is
/// accurate to better than 1 mm within 10 km of the origin. It agrees with Lanelet2's
/// LocalCartesian (a local ENU tangent plane) to better than 1 mm within 4.5 km of the origin (the
/// bundled example map reaches 4.4 km) and to about 1 cm at 10 km, where the two differ by
/// terms of order d^3 / R^2. It is NOT numerically identical to Lanelet2's UtmProjector, which
/// uses the UTM zone's central meridian and scale 0.9996: those coordinates differ from ours by the
/// meridian convergence (about 0.45 deg at 8.4 E in zone 32) and a 0.04 % scale. Nodes carrying
/// both `local_x` and `local_y` tags [m] use those directly (as Autoware maps do).
struct Lanelet2Options : Validatable<Lanelet2Options> {
  double origin_lat_deg = 49.0;  ///< [deg] projection origin latitude (Lanelet2 examples: 49.0)
  double origin_lon_deg = 8.4;   ///< [deg] projection origin longitude (Lanelet2 examples: 8.4)
  /// [m] arc-length step used to resample both bounds before averaging them into the centerline;
  /// 0.5 m keeps curvature at turns while staying small (~20 points per 10 m lanelet).
  double resample_step_m = 0.5;
  /// [m/s] speed limit for lanelets without a `speed_limit` tag (13.89 m/s = 50 km/h, the German
  /// urban default that fits the Karlsruhe example map).
  double default_speed_limit_mps = 13.89;
  /// Lanelet `subtype` values that count as road lanes. A lanelet without a subtype tag counts as
  /// "road" (Lanelet2's default). Not included by default: crosswalk, walkway, bicycle_lane, rail,
  /// bus_lane, emergency_lane and "highway" (Lanelet2's motorway subtype; the example map has 8,
  /// and its road network is the 337 "road" lanelets); add "highway" here to load those too.
  std::vector<std::string> road_subtypes = {"road"};

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Options of the Argoverse 2 map JSON loader.
struct Av2Options : Validatable<Av2Options> {
  /// [m] arc-length step used to resample both lane boundaries before averaging them.
  double resample_step_m = 0.5;
  /// [m/s] speed limit given to every lane: AV2 maps carry none (11.18 m/s = 25 mph, the
  /// default urban limit in Pennsylvania, where the bundled Pittsburgh log was recorded).
  double default_speed_limit_mps = 11.18;
  /// AV2 log map archives are cropped around the log, so lanes at the crop edge list
  /// successors/predecessors that are not in the file (21 + 14 such links in the bundled map).
  /// With true (default) such links are dropped and counted in
  /// LaneMapLoadReport::dropped_dangling_links; with false they are a ValidationError naming the
  /// lane and the missing id (use this to check a map that should be closed).
  bool drop_dangling_links = true;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Projects WGS84 lat/lon [deg] to the local metric frame described at Lanelet2Options [m].
Position2d projectLocalTransverseMercator(double lat_deg, double lon_deg, double origin_lat_deg,
                                          double origin_lon_deg);

/// Loads srq's own YAML lane file (schema above).
/// @throws IoError, ParseError, ValidationError (see the top of this header).
LaneMap loadLaneMapYaml(const std::string& path);

/// Loads the road lanelets of a Lanelet2 OSM file: one lane per lanelet, in the lanelet's
/// direction of travel (bidirectional lanelets, one_way=no, give one lane in their own direction).
/// Bounds: each bound is flipped if needed so the right bound lies to the right of the left one
/// (Lanelet2's own rule), both are resampled to the same number of points and averaged into the
/// centerline; width_m = mean distance of each bound's samples to the other bound. Successors:
/// B follows A when A's left and right bounds end where B's left and right bounds start (same
/// node id, or within 1 cm). Speed limit from a lanelet's `speed_limit` tag ("50" = km/h, or with
/// unit "km/h", "mph", "m/s"), else the default.
/// @throws IoError, ParseError, ValidationError; InvalidArgument if !options.IsValid().
LaneMap loadLanelet2Osm(const std::string& path, const Lanelet2Options& options = {},
                        LaneMapLoadReport* report = nullptr);

/// Loads the lane_segments of an Argoverse 2 map JSON (log_map_archive_*.json): centerline = mean
/// of the left/right boundaries resampled to the same number of points, width_m = mean distance
/// between them, successors/predecessors, is_intersection. All lane types (VEHICLE, BIKE, BUS)
/// load.
/// @throws IoError, ParseError, ValidationError; InvalidArgument if !options.IsValid().
LaneMap loadAv2MapJson(const std::string& path, const Av2Options& options = {},
                       LaneMapLoadReport* report = nullptr);

/// Loads a lane map of the given format; options of the other formats are ignored.
LaneMap loadLaneMap(const std::string& path, LaneMapFormat format,
                    const Lanelet2Options& lanelet2 = {}, const Av2Options& av2 = {},
                    LaneMapLoadReport* report = nullptr);

/// Writes the map in srq's YAML lane schema. Coordinates use the shortest decimal form that reads
/// back to the same double, so loadLaneMapYaml(path) reproduces the map exactly.
/// @throws IoError naming the path if it cannot be written.
void writeLaneMapYaml(const LaneMap& map, const std::string& path);

}  // namespace srq

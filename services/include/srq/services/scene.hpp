#pragma once
// Where a scene's lane map comes from, in one schema for every file that names a lane map:
// recording and bag manifests, the DDS services' inline scene, `srq risk` scenarios and the plan
// input `srq risk` writes for `srq plan`.
//
//   lane_map:
//     file: lanes.yaml                 # relative to the file that names it
//     format: yaml                     # yaml | lanelet2 | av2 (default: from the extension)
//     origin: {lat: 49.0, lon: 8.4}    # lanelet2: the projection origin [deg], required
//
// The earlier keys of `srq risk` scenarios and plan inputs (`path`, `origin_lat_deg`,
// `origin_lon_deg`) still read, with a deprecation message on stderr naming the file and key.

#include <optional>
#include <string>

#include "srq/risk/lane_io.hpp"

namespace srq::config {
class Section;
}

namespace srq::services {

/// A lane map to load: its file, format and (Lanelet2) projection origin.
struct LaneMapSource {
  std::string file;                             ///< resolved path
  LaneMapFormat format = LaneMapFormat::kYaml;  ///< how to read `file`
  std::optional<double> origin_lat_deg;         ///< [deg] Lanelet2 projection origin
  std::optional<double> origin_lon_deg;         ///< [deg]

  /// Lanelet2 loader options with this source's origin (the defaults without one).
  Lanelet2Options lanelet2Options() const;
};

/// Reads a `lane_map:` section; `file` is taken relative to `base_dir`. Lanelet2 needs an origin
/// (a wrong one silently moves the map by kilometres), except in the deprecated schema, which
/// kept Lanelet2Options' default origin and still does.
/// @throws ConfigError naming the file and key (missing file, unknown format, no origin).
LaneMapSource readLaneMapSection(config::Section& lm, const std::string& base_dir);

/// The section as one YAML flow map with an absolute file path, which readLaneMapSection reads
/// back to the same source (the origin with round-trip precision).
std::string laneMapSectionYaml(const LaneMapSource& source);

/// Loads the lane map of `source`. @throws the loaders' srq::Error naming the file.
LaneMap loadSceneLaneMap(const LaneMapSource& source);

}  // namespace srq::services

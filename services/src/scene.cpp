#include "srq/services/scene.hpp"

#include <filesystem>

#include "srq/base/errors.hpp"
#include "srq/services/csv.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {
namespace fs = std::filesystem;

namespace {

void readFormat(config::Section& lm, const std::string& file_key, LaneMapSource& src) {
  if (lm.has("format")) {
    const auto name = lm.require<std::string>("format");
    const auto format = parseLaneMapFormat(name);
    if (!format) {
      lm.fail("format", "must be yaml, lanelet2 or av2, not '" + name + "'");
    }
    src.format = *format;
    return;
  }
  const auto guessed = guessLaneMapFormat(src.file);
  if (!guessed) {
    lm.fail(file_key, "cannot tell the format from the extension; add lane_map.format");
  }
  src.format = *guessed;
}

/// origin: {lat, lon}, or the deprecated origin_lat_deg / origin_lon_deg.
void readOrigin(config::Section& lm, bool deprecated_schema, LaneMapSource& src) {
  if (lm.has("origin")) {
    config::Section origin = lm.child("origin");
    src.origin_lat_deg = origin.require<double>("lat");
    src.origin_lon_deg = origin.require<double>("lon");
    origin.finish();
  } else if (lm.has("origin_lat_deg") || lm.has("origin_lon_deg")) {
    lm.deprecated("origin_lat_deg", "use origin: {lat: .., lon: ..} [deg]");
    // Each half defaults as Lanelet2Options does, as the earlier schema read it.
    const Lanelet2Options defaults;
    double lat = defaults.origin_lat_deg;
    double lon = defaults.origin_lon_deg;
    lm.get("origin_lat_deg", lat);
    lm.get("origin_lon_deg", lon);
    src.origin_lat_deg = lat;
    src.origin_lon_deg = lon;
  } else if (src.format == LaneMapFormat::kLanelet2 && !deprecated_schema) {
    lm.fail("origin", "is required for format lanelet2 ({lat: .., lon: ..} [deg])");
  }
  if (src.origin_lat_deg) {
    if (const auto e = src.lanelet2Options().Validate()) {
      const bool lat = e->field == "origin_lat_deg";
      lm.fail(lm.has("origin") ? (lat ? "origin.lat" : "origin.lon") : e->field, e->message);
    }
  }
}

}  // namespace

Lanelet2Options LaneMapSource::lanelet2Options() const {
  Lanelet2Options l2;
  if (origin_lat_deg && origin_lon_deg) {
    l2.origin_lat_deg = *origin_lat_deg;
    l2.origin_lon_deg = *origin_lon_deg;
  }
  return l2;
}

LaneMapSource readLaneMapSection(config::Section& lm, const std::string& base_dir) {
  const fs::path base(base_dir);
  LaneMapSource src;
  const bool deprecated_schema = !lm.has("file") && lm.has("path");
  const std::string file_key = deprecated_schema ? "path" : "file";
  if (deprecated_schema) {
    lm.deprecated("path", "use lane_map.file");
  }
  src.file = lm.requireFile(base, file_key);
  readFormat(lm, file_key, src);
  readOrigin(lm, deprecated_schema, src);
  lm.finish();
  return src;
}

std::string laneMapSectionYaml(const LaneMapSource& source) {
  std::string out =
      "{file: " + config::yamlQuoted(fs::absolute(source.file).lexically_normal().string()) +
      ", format: " + std::string(laneMapFormatName(source.format));
  if (source.origin_lat_deg && source.origin_lon_deg) {
    out += ", origin: {lat: " + formatRoundTrip(*source.origin_lat_deg) +
           ", lon: " + formatRoundTrip(*source.origin_lon_deg) + "}";
  }
  return out + "}";
}

LaneMap loadSceneLaneMap(const LaneMapSource& source) {
  return loadLaneMap(source.file, source.format, source.lanelet2Options());
}

}  // namespace srq::services

#pragma once
// Risk heatmap images for people (DESIGN: Interfaces, "Risk heatmap image export"): the RiskMap in
// a perceptual colormap over the visibility raster, with lanes, route, ego, nodes, phantom sets,
// speed limits, a colour bar and a title. Shared by `srq risk`, `srq process` and the DDS service.
// OpenCV stays inside heatmap.cpp.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "srq/risk/grid.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/risk/route.hpp"

namespace srq::services {

/// Look of the heatmap.
struct HeatmapOptions {
  int pixels_per_cell = 2;  ///< [px/cell] upscaling of the raster (500 cells -> 1000 px)
  /// [risk units] value mapped to the top of the colour bar; <= 0: the map's maximum.
  double risk_max = 0.0;
  /// [risk units] values at or below this are not drawn (the raster shows through).
  double risk_min_visible = 1e-6;
  double risk_alpha = 0.75;     ///< [-] opacity of the risk layer at full risk
  bool colormap_turbo = false;  ///< false: inferno (perceptual, dark to bright); true: turbo
  bool draw_lanes = true;       ///< lane centerlines
  bool draw_nodes = true;       ///< intersecting nodes by class
  bool draw_zones = true;       ///< PVS segments, PPZ runs, static stop point
  int colorbar_width_px = 90;   ///< [px] colour bar panel on the right
  int title_height_px = 28;     ///< [px] title line on top

  bool IsValid(std::string* why) const;
};

/// Optional extras drawn on top.
struct HeatmapOverlay {
  /// Speed limit markers along the route: (route s [m], limit [m/s]), drawn as a tick across the
  /// route labelled in km/h.
  std::vector<std::pair<double, double>> speed_limits;
  std::string title;  ///< title line (empty: method and maximum risk)
};

/// An 8-bit RGB image, row-major, 3 bytes per pixel, row 0 at the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Renders the heatmap (+y up: the raster's last row is the image's top row).
/// Occluded cells grey, occupied dark, visible light; risk blended in inferno/turbo; lanes thin
/// grey-blue, route thick green, ego footprint red; nodes: static relevant = filled blue, static
/// irrelevant = hollow blue, dynamic relevant = filled red, dynamic irrelevant = hollow orange;
/// dynamic PVS magenta, PPZ runs cyan, static stop point a blue bar across the route.
/// @throws InvalidArgument if risk and visibility geometries differ or options are invalid.
RgbImage renderHeatmap(const VisibilityGrid& visibility, const FloatGrid& risk,
                       const risk::RiskResult& result, const LaneMap& map, const Route& route,
                       const risk::EgoState& ego, const HeatmapOverlay& overlay,
                       const HeatmapOptions& options);

/// The same as raw bytes with the size in *width / *height (DDS sensor_msgs/Image rgb8).
std::vector<std::uint8_t> renderHeatmapRgb(const VisibilityGrid& visibility, const FloatGrid& risk,
                                           const risk::RiskResult& result, const LaneMap& map,
                                           const Route& route, const risk::EgoState& ego,
                                           const HeatmapOverlay& overlay,
                                           const HeatmapOptions& options, int* width, int* height);

/// Everything one heatmap needs, by pointer (the caller owns the data), for callers that pass
/// the pieces around as one value.
struct HeatmapScene {
  const VisibilityGrid* visibility = nullptr;
  const FloatGrid* risk = nullptr;
  const risk::RiskResult* result = nullptr;
  const LaneMap* map = nullptr;
  const Route* route = nullptr;
  risk::EgoState ego;
  HeatmapOverlay overlay;
  HeatmapOptions options;
  std::string title;  ///< overrides overlay.title when not empty
};

/// Renders and writes a PNG. @throws IoError naming the file; InvalidArgument as renderHeatmap.
void writeHeatmapPng(const VisibilityGrid& visibility, const FloatGrid& risk,
                     const risk::RiskResult& result, const LaneMap& map, const Route& route,
                     const risk::EgoState& ego, const HeatmapOverlay& overlay,
                     const HeatmapOptions& options, const std::string& path);
/// @throws InvalidArgument if a pointer of the scene is null; IoError naming the file.
void writeHeatmapPng(const HeatmapScene& scene, const std::string& path);
/// Writes an RgbImage as PNG. @throws IoError naming the file.
void writePng(const RgbImage& image, const std::string& path);

/// Writes a raw float raster as a single-channel 32-bit float TIFF, rows flipped so +y is up
/// (the same orientation as the PNG and the map_server PGM). @throws IoError naming the file.
void writeFloatTiff(const FloatGrid& grid, const std::string& path);
/// Alias of writeFloatTiff for risk maps.
inline void writeRiskTiff(const FloatGrid& grid, const std::string& path) {
  writeFloatTiff(grid, path);
}

}  // namespace srq::services

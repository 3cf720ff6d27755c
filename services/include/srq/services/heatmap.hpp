#pragma once
// Risk heatmap images for people: the RiskMap in
// a perceptual colormap over the visibility raster, with lanes, route, ego, nodes, phantom sets,
// speed limits, a colour bar and a title. Shared by `srq risk`, `srq process` and the DDS service.
// OpenCV stays inside heatmap.cpp.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/risk/route.hpp"
#include "srq/services/palette.hpp"

namespace srq::services {

/// Look of the heatmap.
struct HeatmapOptions : Validatable<HeatmapOptions> {
  int pixels_per_cell = 2;  ///< [px/cell] upscaling of the raster (500 cells -> 1000 px)
  /// [risk units] value mapped to the top of the colour bar; <= 0: the largest risk in the map,
  /// rounded up to a tick.
  double risk_max = 0.0;
  /// [risk units] values at or below this are never drawn (the raster shows through).
  double risk_min_visible = 1e-6;
  /// [-] risk below this fraction of the colour bar's top is not drawn either, so that a faint
  /// tail of the risk map does not tint the raster; the colour bar shows the cut.
  double risk_threshold_fraction = 0.02;
  /// [-] strength of the risk overlay above the threshold: the raster's colour is multiplied by
  /// (1 - a) + a * colour, a filter that keeps the visibility state's lightness at any risk.
  double risk_alpha = 0.85;
  bool draw_lanes = true;       ///< lane centerlines
  bool draw_nodes = true;       ///< intersecting nodes by class
  bool draw_zones = true;       ///< PVS segments, PPZ runs, static stop point
  bool draw_legend = true;      ///< legend under the colour bar
  int colorbar_width_px = 200;  ///< [px] right panel: colour bar and legend
  int title_height_px = 28;     ///< [px] title line on top

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Optional extras drawn on top.
struct HeatmapOverlay {
  /// Speed limit markers along the route: (route s [m], limit [m/s]), drawn as a tick across the
  /// route labelled in m/s (the one speed unit of every picture).
  std::vector<std::pair<double, double>> speed_limits;
  std::string title;  ///< title line (empty: method and maximum risk)
};

/// An 8-bit RGB image, row-major, 3 bytes per pixel, row 0 at the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  /// The pixel at column x, row y. @throws InvalidArgument outside the image.
  Rgb at(int x, int y) const;
};

/// An axis-aligned pixel rectangle: columns [x, x + width), rows [y, y + height).
struct PixelBox {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
  bool contains(int px, int py) const {
    return px >= x && px < x + width && py >= y && py < y + height;
  }
  bool intersects(const PixelBox& o) const {
    return !empty() && !o.empty() && x < o.x + o.width && o.x < x + width && y < o.y + o.height &&
           o.y < y + height;
  }
  bool inside(const PixelBox& o) const {
    return x >= o.x && y >= o.y && x + width <= o.x + o.width && y + height <= o.y + o.height;
  }
};

/// A text label on the map (speed limits, the stop point) and the box it occupies.
struct HeatmapLabel {
  std::string text;
  PixelBox box;
  double route_s_m = 0.0;  ///< [m] what it labels
  int anchor_x = 0;        ///< [px] end of the route tick the label belongs to
  int anchor_y = 0;        ///< [px]
};

/// One legend row: the swatch drawn left of the text, and the text.
struct LegendRow {
  enum class Swatch {
    kVisible,
    kOccluded,
    kOccupied,
    kEgo,
    kRoute,
    kLane,
    kDynamicNodes,
    kStaticNodes,
    kPvs,
    kPpz,
    kStop,
    kLimit
  };
  Swatch swatch = Swatch::kVisible;
  std::string text;
  PixelBox swatch_box;
};

/// Where everything of a heatmap goes, computed before drawing (and by tests). Labels are placed
/// so that they never cover the ego, each other, or leave the map; a label with no free place is
/// left out (its value is in the title or the CSV files).
struct HeatmapLayout {
  int width = 0;
  int height = 0;
  PixelBox title;
  PixelBox map;            ///< the raster
  PixelBox colorbar;       ///< the colour ramp itself
  PixelBox legend;         ///< the legend rows (empty when draw_legend is false)
  PixelBox ego;            ///< bounding box of the ego footprint and heading tick
  int node_radius_px = 0;  ///< [px] radius of an intersecting node's marker (0.6 m, >= 3 px)
  std::vector<HeatmapLabel> labels;
  std::vector<LegendRow> legend_rows;
  double risk_max = 0.0;        ///< [risk units] largest risk of the map
  double route_risk_max = 0.0;  ///< [risk units] largest risk along the route (route profile)
  double colorbar_top = 0.0;    ///< [risk units] top of the colour bar; 0: no risk to show
  double threshold = 0.0;       ///< [risk units] risk at or below this is not drawn
  std::vector<double> ticks;    ///< [risk units] colour bar ticks, 0 first (empty: no risk)
};

/// The layout renderHeatmap() draws with (same arguments). @throws as renderHeatmap.
HeatmapLayout heatmapLayout(const VisibilityGrid& visibility, const FloatGrid& risk,
                            const risk::RiskResult& result, const LaneMap& map, const Route& route,
                            const risk::EgoState& ego, const HeatmapOverlay& overlay,
                            const HeatmapOptions& options);

/// Renders the heatmap (+y up: the raster's last row is the image's top row), colours from
/// srq/services/palette.hpp. Visible cells light, occluded mid grey with diagonal stripes,
/// occupied near black; risk above the threshold as a transparent light-yellow-to-red filter
/// (never over occupied cells, stripes drawn over it), so the three states read under any risk.
/// Lanes thin grey-blue, route thick green, ego a filled blue box; dynamic nodes violet circles,
/// static nodes teal squares (filled: relevant, hollow: not); dynamic PVS magenta, PPZ runs cyan,
/// static stop point a dark blue bar; speed limits black ticks labelled in m/s. Right panel: the
/// colour bar (ticks on the risk shown, "no risk" when there is none, the map's and the route's
/// maximum marked) and the legend.
/// @throws InvalidArgument if risk and visibility geometries differ or options are invalid.
RgbImage renderHeatmap(const VisibilityGrid& visibility, const FloatGrid& risk,
                       const risk::RiskResult& result, const LaneMap& map, const Route& route,
                       const risk::EgoState& ego, const HeatmapOverlay& overlay,
                       const HeatmapOptions& options);

/// The visibility raster alone in the heatmap's colours, with a three-row legend
/// (`srq visibility`'s visibility.png). @throws InvalidArgument for an inconsistent raster.
RgbImage renderVisibility(const VisibilityGrid& visibility, int pixels_per_cell = 2);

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
/// Heatmaps as an MJPG AVI video (OpenCV's own MJPG writer, through the codecs plugin), one video
/// frame per heatmap. The file is opened at the first frame with that frame's size; a later frame
/// of another size is scaled to it.
class HeatmapVideo {
 public:
  /// @param fps_hz [1/s] playback rate (the recording's frame rate)
  /// @throws InvalidArgument when fps_hz is not finite and > 0.
  HeatmapVideo(std::string path, double fps_hz);
  ~HeatmapVideo();
  HeatmapVideo(const HeatmapVideo&) = delete;
  HeatmapVideo& operator=(const HeatmapVideo&) = delete;
  HeatmapVideo(HeatmapVideo&&) = delete;
  HeatmapVideo& operator=(HeatmapVideo&&) = delete;

  /// Appends one frame. @throws IoError naming the file (plugin missing, cannot write).
  void write(const RgbImage& image);
  /// Finishes the file; further writes throw. Also done by the destructor.
  void close();
  std::size_t frames() const { return frames_; }

 private:
  struct Impl;
  std::string path_;
  double fps_hz_;
  std::size_t frames_ = 0;
  std::unique_ptr<Impl> impl_;
};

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

#pragma once
// The one palette of every picture srq draws: the risk heatmaps (`srq risk`, `srq process`, the
// perception service's heatmap topic), the visibility PNG and the evaluation's plots. Header-only
// and free of OpenCV so that every module can use it.
//
// Rules the colours follow, so that a picture reads at a glance:
// - the visibility raster is grey-scale (visible light, occluded mid grey and striped, occupied
//   near black), the risk overlay is chromatic (light yellow to red) and never grey, so the
//   raster's state and the risk read independently;
// - risk is laid over the raster like a coloured filter (multiplied), so a cell's lightness, i.e.
//   its visibility state, survives any risk colour; stripes mark occluded cells on top of that;
// - marks are in hues the risk map does not use (blue, teal, violet, magenta, cyan, green, black);
// - the ego is the only blue filled shape.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace srq::services {

/// An 8-bit sRGB colour.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend constexpr bool operator==(const Rgb&, const Rgb&) = default;
};

namespace palette {

// Visibility raster.
inline constexpr Rgb kVisible{248, 248, 248};
inline constexpr Rgb kOccluded{170, 170, 170};
inline constexpr Rgb kOccupied{40, 40, 40};
/// Occluded cells carry diagonal stripes (this factor darkens the pixel under a stripe), drawn
/// after the risk overlay so that "occluded" survives any risk colour.
inline constexpr double kHatchDarken = 0.7;
inline constexpr int kHatchPeriodPx = 6;  ///< [px] stripe spacing

// Map marks.
inline constexpr Rgb kLane{120, 150, 190};
inline constexpr Rgb kRoute{30, 160, 60};
inline constexpr Rgb kEgo{0, 95, 255};
inline constexpr Rgb kDynamicNode{120, 40, 200};
inline constexpr Rgb kStaticNode{0, 140, 140};
inline constexpr Rgb kPvs{225, 0, 185};
inline constexpr Rgb kPpz{0, 185, 230};
inline constexpr Rgb kStop{0, 0, 150};
inline constexpr Rgb kLimit{20, 20, 20};

// Panels and text.
inline constexpr Rgb kBackground{255, 255, 255};
inline constexpr Rgb kText{20, 20, 20};
inline constexpr Rgb kGrid{220, 220, 220};
inline constexpr Rgb kGuide{225, 0, 185};  ///< threshold lines in plots (same hue as the PVS)

/// Curves of a plot, in order (blue, red, green, orange, violet, teal).
inline constexpr std::array<Rgb, 6> kSeries{Rgb{0, 90, 200},  Rgb{210, 30, 30},  Rgb{30, 160, 60},
                                            Rgb{240, 150, 0}, Rgb{120, 40, 200}, Rgb{0, 140, 140}};

/// The risk colour map: t in [0, 1] (0 = the lowest risk drawn, 1 = the top of the colour bar),
/// light yellow -> orange -> red (stops of the sequential ColorBrewer YlOrRd map). Light at the
/// low end, so that low risk over a visible cell still looks light, not grey; not darker than
/// red at the top, so that the raster's grey levels still show through it.
inline Rgb riskColour(double t) {
  constexpr std::array<Rgb, 4> kStops{Rgb{255, 237, 160}, Rgb{254, 178, 76}, Rgb{240, 59, 32},
                                      Rgb{189, 0, 38}};
  const double u = std::clamp(std::isfinite(t) ? t : 1.0, 0.0, 1.0) * (kStops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(u), kStops.size() - 2);
  const double f = u - static_cast<double>(i);
  auto mix = [f](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround((1.0 - f) * a + f * b));
  };
  return {mix(kStops[i].r, kStops[i + 1].r), mix(kStops[i].g, kStops[i + 1].g),
          mix(kStops[i].b, kStops[i + 1].b)};
}

/// The colour as 0xBBGGRR (the eval's PlotCurve convention).
constexpr int bgrHex(Rgb c) { return c.b << 16 | c.g << 8 | c.r; }

}  // namespace palette
}  // namespace srq::services

// The heatmap `srq process` writes shows risk exactly where the RiskMap has it.
//
// Definition checked here, on frame 0 of the bundled sample, rendered as `srq process` renders it
// (default HeatmapOptions, nodes, zones, route, ego and speed-limit markers drawn):
//   R1 = render(visibility, risk), R0 = render(visibility, risk := 0), same everything else.
//   A pixel p of the map panel "shows the raster" when no overlay (lane, route, node, marker,
//   ego, label; anti-aliased) covers more than half of it: rendering an all-VISIBLE and an
//   all-OCCUPIED raster (risk 0) gives colours there that differ by at least half of D, the
//   largest such difference anywhere (max over RGB channels). For every pixel that shows the
//   raster, with c(p) its cell (column px / k, row H - 1 - (py - title) / k for k pixels per
//   cell, +y up) and T the layout's threshold:
//       R1(p) != R0(p)   <=>   risk(c(p)) > T and c(p) is not occupied.
// The other tests check the rest of what a reader relies on: legend, palette, labels, colour bar.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <tuple>

#include "risk/test_utils.hpp"
#include "services/sample_input.hpp"
#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/heatmap.hpp"
#include "srq/services/recording.hpp"

namespace srq::services {
namespace {

std::string fmtSpeed(double v_mps) { return formatted("%.1f m/s", v_mps); }

/// Frame 0 of the bundled sample through the whole chain, once for all tests.
struct Sample {
  std::unique_ptr<FramePipeline> pipeline;
  FrameOutput o;
  HeatmapOverlay overlay;
  HeatmapOptions options;

  RgbImage render(const VisibilityGrid& vis, const FloatGrid& risk) const {
    return renderHeatmap(vis, risk, o.risk, pipeline->laneMap(), pipeline->route(), o.ego, overlay,
                         options);
  }
  HeatmapLayout layout(const FloatGrid& risk) const {
    return heatmapLayout(o.visibility, risk, o.risk, pipeline->laneMap(), pipeline->route(), o.ego,
                         overlay, options);
  }
};

const Sample& sample() {
  static const Sample s = [] {
    const Recording rec = loadRecording(SRQ_DATA_DIR "/samples/av2_7fab2350");
    Sample r;
    r.pipeline =
        std::make_unique<FramePipeline>(defaultConfig(), loadSceneLaneMap(rec.lane_map), rec.route);
    r.o = r.pipeline->process(test::inputOf(rec, 0));
    r.overlay.speed_limits = {{r.o.ego_route_s_m, r.o.speed_limit_mps}};
    for (const auto& c : r.o.limits.clusters) {
      if (c.hasLimit()) {
        r.overlay.speed_limits.emplace_back(c.weighted_s_m, c.v_limit_mps);
      }
    }
    r.overlay.title = "test";
    return r;
  }();
  return s;
}

struct Rendered {
  RgbImage with_risk;
  RgbImage without_risk;
  RgbImage all_visible;
  RgbImage all_occupied;
  FloatGrid risk;
  HeatmapOptions options;
  HeatmapLayout layout;
};

Rendered renderSampleFrame() {
  const Sample& s = sample();
  Rendered r;
  r.risk = s.o.risk_map;
  r.options = s.options;
  r.layout = s.layout(s.o.risk_map);
  const FloatGrid zero = FloatGrid::zeros(s.o.risk_map.geometry);
  r.with_risk = s.render(s.o.visibility, s.o.risk_map);
  r.without_risk = s.render(s.o.visibility, zero);
  const GridGeometry& g = s.o.visibility.geometry;
  r.all_visible = s.render(VisibilityGrid::filled(g, CellState::kVisible), zero);
  r.all_occupied = s.render(VisibilityGrid::filled(g, CellState::kOccupied), zero);
  return r;
}

/// Largest channel difference of two images at a pixel.
int pixelDiff(const RgbImage& a, const RgbImage& b, int x, int y) {
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * a.width + x);
  int d = 0;
  for (int ch = 0; ch < 3; ++ch) {
    d = std::max(d, std::abs(static_cast<int>(a.rgb[i + ch]) - static_cast<int>(b.rgb[i + ch])));
  }
  return d;
}

int colourDiff(Rgb a, Rgb b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

bool hatchPixel(int x, int y) { return (x + y) % palette::kHatchPeriodPx == 0; }

/// Map pixels no mark covers (see the file comment), from the all-visible / all-occupied pair.
std::vector<bool> rasterMask(const Rendered& r) {
  const PixelBox& m = r.layout.map;
  int full_diff = 0;
  for (int py = m.y; py < m.y + m.height; ++py) {
    for (int px = m.x; px < m.x + m.width; ++px) {
      full_diff = std::max(full_diff, pixelDiff(r.all_visible, r.all_occupied, px, py));
    }
  }
  std::vector<bool> mask(static_cast<std::size_t>(r.with_risk.width) * r.with_risk.height, false);
  for (int py = m.y; py < m.y + m.height; ++py) {
    for (int px = m.x; px < m.x + m.width; ++px) {
      mask[static_cast<std::size_t>(py) * r.with_risk.width + px] =
          2 * pixelDiff(r.all_visible, r.all_occupied, px, py) >= full_diff;
    }
  }
  return mask;
}

TEST(ProcessHeatmap, PixelsDifferFromTheBackgroundExactlyWhereRiskIsPositive) {
  const Rendered r = renderSampleFrame();
  const VisibilityGrid& vis = sample().o.visibility;
  const GridGeometry& g = r.risk.geometry;
  const int k = r.options.pixels_per_cell;
  const int title = r.options.title_height_px;
  ASSERT_EQ(r.layout.map.width, g.width * k);
  ASSERT_EQ(r.layout.map.height, g.height * k);
  ASSERT_EQ(r.with_risk.width, r.layout.width);
  ASSERT_EQ(r.with_risk.height, r.layout.height);
  ASSERT_EQ(r.with_risk.width, g.width * k + r.options.colorbar_width_px);
  ASSERT_EQ(r.with_risk.height, g.height * k + title);  // the legend fits beside the map
  ASSERT_EQ(r.without_risk.width, r.with_risk.width);

  // D: how far apart visible and occupied cells are drawn where nothing covers them.
  int full_diff = 0;
  for (int py = title; py < r.with_risk.height; ++py) {
    for (int px = 0; px < g.width * k; ++px) {
      full_diff = std::max(full_diff, pixelDiff(r.all_visible, r.all_occupied, px, py));
    }
  }
  ASSERT_GT(full_diff, 100) << "visible and occupied must look different";

  const double T = r.layout.threshold;
  ASSERT_GT(T, r.options.risk_min_visible);
  std::size_t raster_pixels = 0;
  std::size_t risk_pixels = 0;
  std::size_t overlay_pixels = 0;
  std::size_t differ_without_risk = 0;
  std::size_t same_with_risk = 0;
  for (int py = title; py < r.with_risk.height; ++py) {
    for (int px = 0; px < g.width * k; ++px) {
      if (2 * pixelDiff(r.all_visible, r.all_occupied, px, py) < full_diff) {
        ++overlay_pixels;  // an overlay covers more than half of this pixel
        continue;
      }
      ++raster_pixels;
      const CellIndex c(px / k, g.height - 1 - (py - title) / k);
      const bool risky = r.risk.at(c) > T && vis.at(c) != CellState::kOccupied;
      const bool differs = pixelDiff(r.with_risk, r.without_risk, px, py) > 0;
      risk_pixels += risky ? 1 : 0;
      differ_without_risk += (differs && !risky) ? 1 : 0;
      same_with_risk += (!differs && risky) ? 1 : 0;
    }
  }
  EXPECT_EQ(differ_without_risk, 0u) << "risk colour outside cells with risk above the threshold";
  EXPECT_EQ(same_with_risk, 0u) << "cells with risk drawn like the background";
  // The check is not vacuous: most of the map panel shows the raster, and the sample has risk.
  EXPECT_GT(raster_pixels, 9 * overlay_pixels);
  EXPECT_GT(risk_pixels, 10000u);
}

// Sub-threshold risk leaves a visible cell exactly the visible colour, an occluded one the
// occluded colour (and its stripes), an occupied one occupied, whatever risk is painted there.
TEST(ProcessHeatmap, SubThresholdRiskKeepsTheVisibilityColours) {
  const Sample& s = sample();
  const Rendered r = renderSampleFrame();
  const double T = r.layout.threshold;
  // The real risk map (it sets the scale) with a faint tail under T on every risk-free cell.
  FloatGrid faint = s.o.risk_map;
  for (float& v : faint.values) {
    if (v == 0.0F) {
      v = static_cast<float>(0.5 * T);
    }
  }
  ASSERT_DOUBLE_EQ(s.layout(faint).threshold, T);
  const RgbImage img = s.render(s.o.visibility, faint);
  const std::vector<bool> raster = rasterMask(r);
  const GridGeometry& g = faint.geometry;
  const int k = r.options.pixels_per_cell;
  std::map<CellState, std::size_t> checked;
  for (int py = r.layout.map.y; py < r.layout.map.y + r.layout.map.height; ++py) {
    for (int px = 0; px < r.layout.map.width; ++px) {
      if (!raster[static_cast<std::size_t>(py) * img.width + px]) {
        continue;
      }
      const CellIndex c(px / k, g.height - 1 - (py - r.layout.map.y) / k);
      if (!(faint.at(c) <= T)) {
        continue;
      }
      // The faint tail changes nothing ...
      ASSERT_EQ(img.at(px, py), r.without_risk.at(px, py)) << "pixel " << px << "," << py;
      // ... and where no mark touches the pixel at all, it is exactly the state's colour.
      if (r.all_visible.at(px, py) != palette::kVisible ||
          r.all_occupied.at(px, py) != palette::kOccupied) {
        continue;
      }
      const CellState st = s.o.visibility.at(c);
      const Rgb want = st == CellState::kVisible    ? palette::kVisible
                       : st == CellState::kOccupied ? palette::kOccupied
                                                    : palette::kOccluded;
      if (st != CellState::kVisible && st != CellState::kOccupied && hatchPixel(px, py)) {
        continue;  // stripe pixels: checked in ThreeStatesReadUnderAnyRisk
      }
      ASSERT_EQ(img.at(px, py), want) << "pixel " << px << "," << py;
      ++checked[st];
    }
  }
  EXPECT_GT(checked[CellState::kVisible], 50000u);
  EXPECT_GT(checked[CellState::kOccluded], 50000u);
  EXPECT_GT(checked[CellState::kOccupied], 1000u);
}

// Visible, occluded and occupied stay apart at the lowest and the highest risk drawn: at least
// 40 levels in some channel between any two, and the occluded stripes stand out.
TEST(ProcessHeatmap, ThreeStatesReadUnderAnyRisk) {
  const Sample& s = sample();
  const Rendered r = renderSampleFrame();
  const std::vector<bool> raster = rasterMask(r);
  const GridGeometry& g = s.o.visibility.geometry;
  const double top = r.layout.colorbar_top;
  ASSERT_GT(top, 0.0);
  for (const double level : {r.layout.threshold * 1.01, 0.5 * top, top}) {
    SCOPED_TRACE("risk " + std::to_string(level));
    // The scale stays the sample's: one cell at the top of the bar, the rest at `level`.
    FloatGrid uniform = FloatGrid::zeros(g);
    std::fill(uniform.values.begin(), uniform.values.end(), static_cast<float>(level));
    uniform.values.front() = static_cast<float>(top);
    std::map<CellState, Rgb> plain;
    std::map<CellState, Rgb> stripe;
    for (const CellState st : {CellState::kVisible, CellState::kOccluded, CellState::kOccupied}) {
      const RgbImage img = s.render(VisibilityGrid::filled(g, st), uniform);
      // A raster pixel far from everything: the most common plain and stripe colours.
      std::array<std::map<std::tuple<int, int, int>, std::size_t>, 2> counts;
      for (int py = r.layout.map.y; py < r.layout.map.y + r.layout.map.height; ++py) {
        for (int px = 0; px < r.layout.map.width; ++px) {
          if (raster[static_cast<std::size_t>(py) * img.width + px]) {
            const Rgb c = img.at(px, py);
            ++counts[hatchPixel(px, py) ? 1 : 0][{c.r, c.g, c.b}];
          }
        }
      }
      for (int h = 0; h < 2; ++h) {
        ASSERT_FALSE(counts[h].empty());
        const auto best = std::max_element(counts[h].begin(), counts[h].end(),
                                           [](auto& a, auto& b) { return a.second < b.second; });
        const auto [cr, cg, cb] = best->first;
        (h == 0 ? plain : stripe)[st] =
            Rgb{static_cast<std::uint8_t>(cr), static_cast<std::uint8_t>(cg),
                static_cast<std::uint8_t>(cb)};
      }
    }
    EXPECT_GE(colourDiff(plain[CellState::kVisible], plain[CellState::kOccluded]), 40);
    EXPECT_GE(colourDiff(plain[CellState::kOccluded], plain[CellState::kOccupied]), 40);
    EXPECT_GE(colourDiff(plain[CellState::kVisible], plain[CellState::kOccupied]), 40);
    EXPECT_GE(colourDiff(plain[CellState::kOccluded], stripe[CellState::kOccluded]), 30)
        << "occluded cells keep their stripes under risk";
    EXPECT_EQ(plain[CellState::kVisible], stripe[CellState::kVisible]) << "no stripes on visible";
    EXPECT_EQ(plain[CellState::kOccupied], palette::kOccupied) << "risk never over obstacles";
  }
}

TEST(ProcessHeatmap, LegendSitsInThePanelWithThePaletteColours) {
  const Rendered r = renderSampleFrame();
  const HeatmapLayout& L = r.layout;
  const PixelBox panel{L.map.width, L.map.y, r.options.colorbar_width_px, L.map.height};
  ASSERT_EQ(L.legend_rows.size(), 12u);
  EXPECT_TRUE(L.legend.inside(panel));
  EXPECT_TRUE(L.colorbar.inside(panel));
  EXPECT_FALSE(L.legend.intersects(L.colorbar));
  EXPECT_EQ(L.legend_rows[0].text, "visible");
  EXPECT_EQ(L.legend_rows[1].text, "occluded");
  EXPECT_EQ(L.legend_rows[2].text, "occupied");
  EXPECT_EQ(L.legend_rows[3].text, "ego");
  for (std::size_t i = 0; i < L.legend_rows.size(); ++i) {
    EXPECT_TRUE(L.legend_rows[i].swatch_box.inside(L.legend)) << L.legend_rows[i].text;
    if (i > 0) {
      EXPECT_FALSE(L.legend_rows[i].swatch_box.intersects(L.legend_rows[i - 1].swatch_box));
    }
  }
  auto centre = [&](std::size_t row, int dx = 0) {
    const PixelBox& b = L.legend_rows[row].swatch_box;
    return r.with_risk.at(b.x + b.width / 2 + dx, b.y + b.height / 2);
  };
  EXPECT_EQ(centre(0), palette::kVisible);
  EXPECT_EQ(centre(2), palette::kOccupied);
  const PixelBox& occ = L.legend_rows[1].swatch_box;
  const int cx = occ.x + occ.width / 2;
  const int cy = occ.y + occ.height / 2;
  const int plain_dx = hatchPixel(cx, cy) ? 1 : 0;
  EXPECT_EQ(centre(1, plain_dx), palette::kOccluded);
  int stripe_dx = 0;
  while (!hatchPixel(cx + stripe_dx, cy)) {
    ++stripe_dx;
  }
  EXPECT_GE(colourDiff(centre(1, stripe_dx), palette::kOccluded), 30);
  EXPECT_EQ(centre(3, -8), palette::kEgo);
  // Text to the right of every swatch: dark pixels in the row.
  for (const LegendRow& row : L.legend_rows) {
    int dark = 0;
    for (int x = row.swatch_box.x + row.swatch_box.width + 4; x < L.legend.x + L.legend.width;
         ++x) {
      for (int y = row.swatch_box.y; y < row.swatch_box.y + row.swatch_box.height; ++y) {
        dark += colourDiff(r.with_risk.at(x, y), palette::kBackground) > 120 ? 1 : 0;
      }
    }
    EXPECT_GT(dark, 10) << row.text;
  }
}

TEST(ProcessHeatmap, EgoAndNodesHaveTheirOwnColours) {
  EXPECT_GE(colourDiff(palette::kEgo, palette::kDynamicNode), 60);
  EXPECT_GE(colourDiff(palette::kEgo, palette::kStaticNode), 60);
  EXPECT_GE(colourDiff(palette::kDynamicNode, palette::kStaticNode), 60);
  EXPECT_GE(colourDiff(palette::kOccluded, palette::kOccupied), 100);
  const Sample& s = sample();
  const Rendered r = renderSampleFrame();
  // Ego: its centre pixel is the ego colour, inside the layout's ego box.
  const GridGeometry& g = s.o.visibility.geometry;
  const int k = r.options.pixels_per_cell;
  auto toPx = [&](const Position2d& p) {
    const int x = static_cast<int>(std::lround((p.x() - g.origin_m.x()) / g.resolution_m * k));
    const int y = static_cast<int>(
        std::lround(r.layout.map.y + (g.height - (p.y() - g.origin_m.y()) / g.resolution_m) * k));
    return std::pair{x, y};
  };
  const risk::EgoState& ego = s.o.ego;
  const Position2d behind =
      ego.position_m - 0.3 * ego.length_m * Vector2d(std::cos(ego.yaw_rad), std::sin(ego.yaw_rad));
  const auto [ex, ey] = toPx(behind);
  EXPECT_TRUE(r.layout.ego.contains(ex, ey));
  EXPECT_EQ(r.with_risk.at(ex, ey), palette::kEgo);
  // Relevant dynamic nodes (not under a label, and no other node's marker, its outline and
  // anti-aliasing one pixel beyond its radius, reaching their centre): filled with the node
  // colour.
  std::size_t relevant = 0;
  for (const risk::IntersectingNode& n : s.o.risk.nodes) {
    // Not a structured binding: Clang 14 cannot capture one in the lambda below.
    const std::pair<int, int> px = toPx(n.position_m);
    const int nx = px.first;
    const int ny = px.second;
    const bool labelled =
        std::any_of(r.layout.labels.begin(), r.layout.labels.end(),
                    [&](const HeatmapLabel& l) { return l.box.contains(nx, ny); });
    const bool crowded = std::any_of(s.o.risk.nodes.begin(), s.o.risk.nodes.end(),
                                     [&](const risk::IntersectingNode& m) {
                                       const std::pair<int, int> q = toPx(m.position_m);
                                       const int dx = q.first - nx;
                                       const int dy = q.second - ny;
                                       const int reach = r.layout.node_radius_px + 2;
                                       return &m != &n && dx * dx + dy * dy <= reach * reach;
                                     });
    if (n.is_relevant && !n.is_static && !labelled && !crowded) {
      EXPECT_EQ(r.with_risk.at(nx, ny), palette::kDynamicNode);
      ++relevant;
    }
  }
  EXPECT_GE(relevant, 1u);
}

// Labels never cover the ego or each other and stay on the map, also when the markers crowd
// around the ego (every metre from 3 m behind to 6 m ahead).
TEST(ProcessHeatmap, LabelsAvoidTheEgoAndEachOther) {
  const Sample& s = sample();
  for (const bool crowded : {false, true}) {
    SCOPED_TRACE(crowded ? "crowded" : "sample markers");
    HeatmapOverlay overlay = s.overlay;
    if (crowded) {
      for (int d = -3; d <= 6; ++d) {
        overlay.speed_limits.emplace_back(s.o.ego_route_s_m + d, 5.0 + 0.1 * d);
      }
    }
    const HeatmapLayout L =
        heatmapLayout(s.o.visibility, s.o.risk_map, s.o.risk, s.pipeline->laneMap(),
                      s.pipeline->route(), s.o.ego, overlay, s.options);
    ASSERT_GE(L.labels.size(), crowded ? 6u : 2u);
    for (std::size_t i = 0; i < L.labels.size(); ++i) {
      const HeatmapLabel& a = L.labels[i];
      EXPECT_FALSE(a.box.intersects(L.ego)) << a.text;
      EXPECT_TRUE(a.box.inside(L.map)) << a.text;
      EXPECT_TRUE(a.text == "STOP" || a.text.ends_with(" m/s")) << a.text;
      for (std::size_t j = i + 1; j < L.labels.size(); ++j) {
        EXPECT_FALSE(a.box.intersects(L.labels[j].box)) << a.text << " / " << L.labels[j].text;
      }
    }
    // The ego's own limit (the first marker) is labelled, next to the ego, not on it.
    const auto own = std::find_if(L.labels.begin(), L.labels.end(),
                                  [](const HeatmapLabel& l) { return l.text != "STOP"; });
    ASSERT_NE(own, L.labels.end());
    EXPECT_DOUBLE_EQ(own->route_s_m, s.o.ego_route_s_m);
    EXPECT_EQ(own->text, fmtSpeed(s.o.speed_limit_mps));
  }
}

TEST(ProcessHeatmap, ColourBarIsScaledToTheRiskShown) {
  const Sample& s = sample();
  const HeatmapLayout L = s.layout(s.o.risk_map);
  double map_max = 0.0;
  for (float v : s.o.risk_map.values) {
    map_max = std::max(map_max, static_cast<double>(v));
  }
  double route_max = 0.0;
  for (double v : s.o.risk.route_profile.risk) {
    route_max = std::max(route_max, v);
  }
  EXPECT_DOUBLE_EQ(L.risk_max, map_max);
  EXPECT_DOUBLE_EQ(L.route_risk_max, route_max);
  ASSERT_GT(map_max, 0.0);
  // The top is the first tick at or above the maximum, 4..7 ticks from 0 with a 1/2/2.5/5 step.
  EXPECT_GE(L.colorbar_top, map_max);
  ASSERT_GE(L.ticks.size(), 4u);
  ASSERT_LE(L.ticks.size(), 8u);
  const double step = L.ticks[1] - L.ticks[0];
  EXPECT_EQ(L.ticks.front(), 0.0);
  EXPECT_NEAR(L.ticks.back(), L.colorbar_top, 1e-9);
  EXPECT_LT(L.colorbar_top - step, map_max);
  const double mant = step / std::pow(10.0, std::floor(std::log10(step)));
  EXPECT_TRUE(std::abs(mant - 1) < 1e-9 || std::abs(mant - 2) < 1e-9 ||
              std::abs(mant - 2.5) < 1e-9 || std::abs(mant - 5) < 1e-9)
      << step;
  EXPECT_NEAR(L.threshold, s.options.risk_threshold_fraction * L.colorbar_top, 1e-12);

  // Hand-computed: a map whose largest value is 112 gets 0, 20, ..., 120.
  FloatGrid small = FloatGrid::zeros(s.o.risk_map.geometry);
  small.values[1234] = 112.0F;
  const HeatmapLayout S = s.layout(small);
  EXPECT_DOUBLE_EQ(S.colorbar_top, 120.0);
  ASSERT_EQ(S.ticks.size(), 7u);
  EXPECT_DOUBLE_EQ(S.ticks[1], 20.0);
}

TEST(ProcessHeatmap, ZeroRiskSaysNoRisk) {
  const Sample& s = sample();
  const FloatGrid zero = FloatGrid::zeros(s.o.risk_map.geometry);
  const HeatmapLayout L = s.layout(zero);
  EXPECT_EQ(L.colorbar_top, 0.0);
  EXPECT_TRUE(L.ticks.empty()) << "no column of 0 ticks";
  const RgbImage img = s.render(s.o.visibility, zero);
  // The bar is empty (the visible colour, no ramp) ...
  const PixelBox& b = L.colorbar;
  for (int y = b.y; y < b.y + b.height; y += 7) {
    EXPECT_EQ(img.at(b.x + b.width / 2, y), palette::kVisible) << y;
  }
  // ... with text beside its middle ("no risk") and nothing beside its ends (no ticks).
  auto darkBeside = [&](int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = b.x + b.width + 2; x < L.width - 2; ++x) {
        n += colourDiff(img.at(x, y), palette::kBackground) > 120 ? 1 : 0;
      }
    }
    return n;
  };
  EXPECT_GT(darkBeside(b.y + b.height / 2 - 8, b.y + b.height / 2 + 8), 20);
  EXPECT_EQ(darkBeside(b.y - 6, b.y + 12), 0);
  EXPECT_EQ(darkBeside(b.y + b.height - 12, b.y + b.height + 6), 0);
}

// Lanes are drawn through the map's spatial index, only those that can reach the picture: in a
// city of 5 x 5 copies of the sample map the picture is the sample map's, byte for byte, and a
// lane that only clips the raster's top-left corner (a triangle of 0.6 m legs) is still drawn.
TEST(ProcessHeatmap, LanesAreDrawnFromAroundThePictureOnly) {
  const Sample& s = sample();
  const LaneMap& base = s.pipeline->laneMap();
  const RgbImage plain = s.render(s.o.visibility, s.o.risk_map);
  const auto render = [&](const LaneMap& map) {
    return renderHeatmap(s.o.visibility, s.o.risk_map, s.o.risk, map, s.pipeline->route(), s.o.ego,
                         s.overlay, s.options);
  };
  const LaneMap city = risk::test::tiledCity(base, 5);
  ASSERT_EQ(city.size(), 25 * base.size());
  EXPECT_EQ(render(city).rgb, plain.rgb);

  const GridGeometry& g = s.o.visibility.geometry;
  const Position2d corner = g.origin_m + Position2d(0.0, g.height * g.resolution_m);
  std::vector<Lane> lanes = base.lanes();
  lanes.push_back(Lane{4242424242,
                       Polyline({corner + Position2d(-1.5, -2.1), corner + Position2d(2.1, 1.5)}),
                       3.5,
                       13.89,
                       {},
                       {},
                       false});
  const RgbImage with_corner = render(LaneMap(std::move(lanes)));
  ASSERT_EQ(with_corner.rgb.size(), plain.rgb.size());
  EXPECT_NE(with_corner.rgb, plain.rgb);
}

TEST(ProcessHeatmap, VisibilityImageUsesTheHeatmapPalette) {
  const VisibilityGrid& vis = sample().o.visibility;
  const RgbImage img = renderVisibility(vis, 1);
  const GridGeometry& g = vis.geometry;
  ASSERT_GE(img.width, g.width);
  std::map<CellState, std::size_t> seen;
  for (int row = 0; row < g.height; row += 3) {
    for (int x = 0; x < g.width; x += 3) {
      if (hatchPixel(x, row)) {
        continue;
      }
      const CellState st = vis.at(CellIndex(x, g.height - 1 - row));
      const Rgb want = st == CellState::kVisible    ? palette::kVisible
                       : st == CellState::kOccupied ? palette::kOccupied
                                                    : palette::kOccluded;
      ASSERT_EQ(img.at(x, row), want) << x << "," << row;
      ++seen[st];
    }
  }
  EXPECT_EQ(seen.size(), 3u);
  EXPECT_THROW((void)renderVisibility(vis, 0), InvalidArgument);
}

}  // namespace
}  // namespace srq::services

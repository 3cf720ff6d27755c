// The heatmap `srq process` writes shows risk exactly where the RiskMap has it.
//
// Definition checked here, on frame 0 of the bundled sample, rendered as `srq process` renders it
// (default HeatmapOptions, nodes, zones, route, ego and speed-limit markers drawn):
//   R1 = render(visibility, risk), R0 = render(visibility, risk := 0), same everything else.
//   A pixel p of the map panel "shows the raster" when no overlay (lane, route, node, marker,
//   ego; anti-aliased) covers more than half of it: rendering an all-VISIBLE and an all-OCCUPIED
//   raster (risk 0) gives colours there that differ by at least half of D, the largest such
//   difference anywhere (max over RGB channels). For every pixel that shows the raster, with c(p)
//   its cell (column px / k, row H - 1 - (py - title) / k for k pixels per cell, +y up):
//       R1(p) != R0(p)   <=>   risk(c(p)) > risk_min_visible.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "srq/mapping/cloud_io.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/heatmap.hpp"
#include "srq/services/recording.hpp"

namespace srq::services {
namespace {

struct Rendered {
  RgbImage with_risk;
  RgbImage without_risk;
  RgbImage all_visible;
  RgbImage all_occupied;
  FloatGrid risk;
  HeatmapOptions options;
};

Rendered renderSampleFrame() {
  const Recording rec = loadRecording(SRQ_DATA_DIR "/samples/av2_7fab2350");
  FramePipeline pipeline(defaultConfig(),
                         loadLaneMap(rec.lane_map.file, *parseLaneMapFormat(rec.lane_map.format)),
                         rec.route);
  const RecordingFrame& f = rec.frames.front();
  FrameInput in;
  in.cloud = mapping::readCloud(f.cloud_file, *mapping::cloudFormatFromName(f.format));
  in.cloud_pose_map = rec.cloudPoseMap(f);
  in.sensor_origin_cloud = rec.sensorOriginCloud();
  in.ego = rec.egoState(f);
  in.stamp_s = f.stamp_s;
  const FrameOutput o = pipeline.process(in);

  Rendered r;
  r.risk = o.risk_map;
  HeatmapOverlay overlay;
  overlay.speed_limits = {{o.ego_route_s_m, o.speed_limit_mps}};
  overlay.title = "test";
  const FloatGrid zero = FloatGrid::zeros(o.risk_map.geometry);
  auto render = [&](const VisibilityGrid& vis, const FloatGrid& risk) {
    return renderHeatmap(vis, risk, o.risk, pipeline.laneMap(), pipeline.route(), o.ego, overlay,
                         r.options);
  };
  r.with_risk = render(o.visibility, o.risk_map);
  r.without_risk = render(o.visibility, zero);
  const GridGeometry& g = o.visibility.geometry;
  r.all_visible = render(VisibilityGrid::filled(g, CellState::kVisible), zero);
  r.all_occupied = render(VisibilityGrid::filled(g, CellState::kOccupied), zero);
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

TEST(ProcessHeatmap, PixelsDifferFromTheBackgroundExactlyWhereRiskIsPositive) {
  const Rendered r = renderSampleFrame();
  const GridGeometry& g = r.risk.geometry;
  const int k = r.options.pixels_per_cell;
  const int title = r.options.title_height_px;
  ASSERT_EQ(r.with_risk.width, g.width * k + r.options.colorbar_width_px);
  ASSERT_EQ(r.with_risk.height, g.height * k + title);
  ASSERT_EQ(r.without_risk.width, r.with_risk.width);

  // D: how far apart visible and occupied cells are drawn where nothing covers them.
  int full_diff = 0;
  for (int py = title; py < r.with_risk.height; ++py) {
    for (int px = 0; px < g.width * k; ++px) {
      full_diff = std::max(full_diff, pixelDiff(r.all_visible, r.all_occupied, px, py));
    }
  }
  ASSERT_GT(full_diff, 100) << "visible and occupied must look different";

  std::size_t raster_pixels = 0, risk_pixels = 0, overlay_pixels = 0;
  std::size_t differ_without_risk = 0, same_with_risk = 0;
  for (int py = title; py < r.with_risk.height; ++py) {
    for (int px = 0; px < g.width * k; ++px) {
      if (2 * pixelDiff(r.all_visible, r.all_occupied, px, py) < full_diff) {
        ++overlay_pixels;  // an overlay covers more than half of this pixel
        continue;
      }
      ++raster_pixels;
      const CellIndex c(px / k, g.height - 1 - (py - title) / k);
      const bool risky = r.risk.at(c) > r.options.risk_min_visible;
      const bool differs = pixelDiff(r.with_risk, r.without_risk, px, py) > 0;
      risk_pixels += risky ? 1 : 0;
      differ_without_risk += (differs && !risky) ? 1 : 0;
      same_with_risk += (!differs && risky) ? 1 : 0;
    }
  }
  EXPECT_EQ(differ_without_risk, 0u) << "risk colour outside cells with risk";
  EXPECT_EQ(same_with_risk, 0u) << "cells with risk drawn like the background";
  // The check is not vacuous: most of the map panel shows the raster, and the sample has risk.
  EXPECT_GT(raster_pixels, 9 * overlay_pixels);
  EXPECT_GT(risk_pixels, 10000u);
}

}  // namespace
}  // namespace srq::services

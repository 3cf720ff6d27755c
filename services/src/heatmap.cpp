#include "srq/services/heatmap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "srq/risk/errors.hpp"

namespace srq::services {
namespace {

// Colours (BGR).
const cv::Scalar kOccludedGrey(150, 150, 150);
const cv::Scalar kOccupiedDark(45, 45, 45);
const cv::Scalar kVisibleLight(238, 238, 238);
const cv::Scalar kLane(175, 140, 110);
const cv::Scalar kRoute(40, 170, 40);
const cv::Scalar kEgo(30, 30, 230);
const cv::Scalar kStaticNode(220, 90, 20);
const cv::Scalar kDynamicNode(40, 40, 230);
const cv::Scalar kIrrelevantDynamic(0, 150, 255);
const cv::Scalar kPvs(200, 40, 200);
const cv::Scalar kPpz(220, 220, 0);
const cv::Scalar kStop(200, 60, 0);
const cv::Scalar kText(20, 20, 20);
const cv::Scalar kLimit(0, 90, 200);

bool sameGeometry(const GridGeometry& a, const GridGeometry& b) {
  return a.width == b.width && a.height == b.height &&
         std::abs(a.resolution_m - b.resolution_m) < 1e-12 &&
         (a.origin_m - b.origin_m).norm() < 1e-9;
}

class Canvas {
 public:
  Canvas(const GridGeometry& g, int ppc, int title_h) : g_(g), k_(ppc), title_h_(title_h) {}
  cv::Point px(const Position2d& p) const {
    const double cx = (p.x() - g_.origin_m.x()) / g_.resolution_m * k_;
    const double cy = title_h_ + (g_.height - (p.y() - g_.origin_m.y()) / g_.resolution_m) * k_;
    // Clamp far-away points so that OpenCV's fixed-point drawing never overflows.
    return {static_cast<int>(std::lround(std::clamp(cx, -1e5, 1e5))),
            static_cast<int>(std::lround(std::clamp(cy, -1e5, 1e5)))};
  }
  double pxPerMeter() const { return k_ / g_.resolution_m; }

 private:
  GridGeometry g_;
  int k_;
  int title_h_;
};

void drawPolyline(cv::Mat& img, const Canvas& cv_, const Polyline& line, double s0, double s1,
                  const cv::Scalar& colour, int thickness) {
  if (!(s1 > s0)) {
    return;
  }
  std::vector<cv::Point> pts;
  const double step = std::max(0.25, (s1 - s0) / 400.0);
  for (double s = s0; s < s1; s += step) {
    pts.push_back(cv_.px(line.pointAt(s)));
  }
  pts.push_back(cv_.px(line.pointAt(s1)));
  cv::polylines(img, pts, false, colour, thickness, cv::LINE_AA);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

bool HeatmapOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) {
      *why = m;
    }
    return false;
  };
  if (pixels_per_cell < 1 || pixels_per_cell > 16)
    return fail("pixels_per_cell must be in [1, 16]");
  if (!std::isfinite(risk_max)) return fail("risk_max must be finite");
  if (!(risk_alpha >= 0.0 && risk_alpha <= 1.0)) return fail("risk_alpha must be in [0, 1]");
  if (colorbar_width_px < 0 || title_height_px < 0) return fail("panel sizes must be >= 0");
  return true;
}

RgbImage renderHeatmap(const VisibilityGrid& visibility, const FloatGrid& risk,
                       const risk::RiskResult& result, const LaneMap& map, const Route& route,
                       const risk::EgoState& ego, const HeatmapOverlay& overlay,
                       const HeatmapOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("heatmap options: " + why);
  }
  const GridGeometry& g = visibility.geometry;
  if (!sameGeometry(g, risk.geometry) || visibility.cells.size() != g.cellCount() ||
      risk.values.size() != g.cellCount()) {
    throw InvalidArgument("heatmap: risk map and visibility raster have different geometries");
  }
  const int k = options.pixels_per_cell;
  const int map_w = g.width * k;
  const int map_h = g.height * k;
  const int title_h = options.title_height_px;
  cv::Mat img(map_h + title_h, map_w + options.colorbar_width_px, CV_8UC3,
              cv::Scalar(255, 255, 255));

  // Risk scale.
  double vmax = options.risk_max;
  if (vmax <= 0.0) {
    for (float v : risk.values) {
      vmax = std::max(vmax, static_cast<double>(v));
    }
  }
  const bool has_risk = vmax > options.risk_min_visible;
  const int cmap = options.colormap_turbo ? cv::COLORMAP_TURBO : cv::COLORMAP_INFERNO;

  // Base raster and risk, one pixel per cell, rows flipped (+y up).
  cv::Mat base(g.height, g.width, CV_8UC3);
  cv::Mat level(g.height, g.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < g.height; ++y) {
    const int row = g.height - 1 - y;
    for (int x = 0; x < g.width; ++x) {
      const CellIndex c(x, y);
      const CellState s = visibility.at(c);
      const cv::Scalar& col = s == CellState::kOccupied  ? kOccupiedDark
                              : s == CellState::kVisible ? kVisibleLight
                                                         : kOccludedGrey;
      base.at<cv::Vec3b>(row, x) = cv::Vec3b(static_cast<uchar>(col[0]), static_cast<uchar>(col[1]),
                                             static_cast<uchar>(col[2]));
      if (has_risk) {
        const double v = std::clamp(risk.at(c) / vmax, 0.0, 1.0);
        level.at<uchar>(row, x) = static_cast<uchar>(std::lround(v * 255.0));
      }
    }
  }
  if (has_risk) {
    cv::Mat colour;
    cv::applyColorMap(level, colour, cmap);
    for (int y = 0; y < g.height; ++y) {
      const int row = g.height - 1 - y;
      for (int x = 0; x < g.width; ++x) {
        const float v = risk.at(CellIndex(x, y));
        if (!(v > options.risk_min_visible)) {
          continue;
        }
        // Low risk fades in so the raster stays readable; full risk at risk_alpha.
        const double a = options.risk_alpha * std::min(1.0, 0.35 + 0.65 * v / vmax);
        cv::Vec3b& b = base.at<cv::Vec3b>(row, x);
        const cv::Vec3b& c = colour.at<cv::Vec3b>(row, x);
        for (int ch = 0; ch < 3; ++ch) {
          b[ch] = static_cast<uchar>(std::lround((1.0 - a) * b[ch] + a * c[ch]));
        }
      }
    }
  }
  cv::Mat big;
  cv::resize(base, big, cv::Size(map_w, map_h), 0, 0, cv::INTER_NEAREST);
  big.copyTo(img(cv::Rect(0, title_h, map_w, map_h)));

  const Canvas canvas(g, k, title_h);
  cv::Mat map_roi = img;  // draw on the whole image, then restore the panels
  const double m_px = canvas.pxPerMeter();
  const int thin = std::max(1, k / 2);

  if (options.draw_lanes) {
    for (const Lane& lane : map.lanes()) {
      drawPolyline(map_roi, canvas, lane.centerline, 0.0, lane.centerline.length_m(), kLane, thin);
    }
  }
  drawPolyline(map_roi, canvas, route.path(), 0.0, route.length_m(), kRoute, std::max(2, k));

  if (options.draw_zones) {
    for (const risk::DynamicPvs& pvs : result.dynamic_pvs) {
      for (const risk::LanePiece& pc : pvs.occluded_pieces) {
        if (const Lane* lane = map.find(pc.lane_id)) {
          drawPolyline(map_roi, canvas, lane->centerline, pc.lane_s0_m, pc.lane_s1_m, kPvs,
                       std::max(3, k + 1));
        }
      }
      const cv::Point c = canvas.px(pvs.conflict_position_m);
      const int r = std::max(4, 2 * k);
      cv::line(map_roi, c + cv::Point(-r, -r), c + cv::Point(r, r), kPvs, 2, cv::LINE_AA);
      cv::line(map_roi, c + cv::Point(-r, r), c + cv::Point(r, -r), kPvs, 2, cv::LINE_AA);
    }
    for (const risk::PedestrianLine& line : result.ppz.lines) {
      for (const risk::PedestrianRun& run : line.runs) {
        cv::line(map_roi, canvas.px(line.pointAt(run.u_start_m)),
                 canvas.px(line.pointAt(run.u_end_m)), kPpz, 1, cv::LINE_8);
      }
    }
    if (result.static_pvs) {
      const double s = result.static_pvs->stop_route_s_m;
      const Position2d c = route.path().pointAt(s);
      const Vector2d t = route.path().tangentAt(s);
      const Vector2d n(-t.y(), t.x());
      const double hw = 0.5 * route.widthAt(s);
      cv::line(map_roi, canvas.px(c + hw * n), canvas.px(c - hw * n), kStop, std::max(3, k + 1),
               cv::LINE_AA);
      cv::putText(map_roi, "STOP", canvas.px(c + (hw + 0.5) * n), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  kStop, 1, cv::LINE_AA);
    }
  }
  if (options.draw_nodes) {
    const int r = std::max(3, static_cast<int>(std::lround(0.6 * m_px)));
    for (const risk::IntersectingNode& n : result.nodes) {
      const cv::Point c = canvas.px(n.position_m);
      const cv::Scalar col = n.is_static     ? kStaticNode
                             : n.is_relevant ? kDynamicNode
                                             : kIrrelevantDynamic;
      cv::circle(map_roi, c, r, col, n.is_relevant ? cv::FILLED : 1, cv::LINE_AA);
      if (n.is_relevant) {
        cv::circle(map_roi, c, r, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      }
    }
  }
  for (const auto& [s, v] : overlay.speed_limits) {
    if (s < 0.0 || s > route.length_m()) {
      continue;
    }
    const Position2d c = route.path().pointAt(s);
    const Vector2d t = route.path().tangentAt(s);
    const Vector2d n(-t.y(), t.x());
    const double hw = 0.5 * route.widthAt(s);
    cv::line(map_roi, canvas.px(c + hw * n), canvas.px(c - hw * n), kLimit, 2, cv::LINE_AA);
    cv::putText(map_roi, fmt("%.0f km/h", v * 3.6), canvas.px(c - (hw + 1.0) * n),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, kLimit, 1, cv::LINE_AA);
  }
  {  // Ego footprint, rotated rectangle with a heading tick.
    const Vector2d f(std::cos(ego.yaw_rad), std::sin(ego.yaw_rad));
    const Vector2d l(-f.y(), f.x());
    const double hl = 0.5 * ego.length_m;
    const double hw = 0.5 * ego.width_m;
    const Position2d& p = ego.position_m;
    std::vector<cv::Point> box{canvas.px(p + hl * f + hw * l), canvas.px(p + hl * f - hw * l),
                               canvas.px(p - hl * f - hw * l), canvas.px(p - hl * f + hw * l)};
    cv::polylines(map_roi, box, true, kEgo, 2, cv::LINE_AA);
    cv::line(map_roi, canvas.px(p), canvas.px(p + (hl + 1.0) * f), kEgo, 2, cv::LINE_AA);
  }

  // Panels drawn last (over anything that spilled outside the map area).
  cv::rectangle(img, cv::Rect(0, 0, img.cols, title_h), cv::Scalar(255, 255, 255), cv::FILLED);
  if (options.colorbar_width_px > 0) {
    const int x0 = map_w;
    cv::rectangle(img, cv::Rect(x0, title_h, options.colorbar_width_px, map_h),
                  cv::Scalar(255, 255, 255), cv::FILLED);
    const int bar_top = title_h + 20;
    const int bar_h = std::max(10, map_h - 60);
    const int bar_x = x0 + 10;
    const int bar_w = 18;
    cv::Mat ramp(bar_h, 1, CV_8UC1);
    for (int i = 0; i < bar_h; ++i) {
      ramp.at<uchar>(i, 0) = static_cast<uchar>(255 - (255 * i) / std::max(1, bar_h - 1));
    }
    cv::Mat ramp_col;
    cv::applyColorMap(ramp, ramp_col, cmap);
    cv::Mat ramp_big;
    cv::resize(ramp_col, ramp_big, cv::Size(bar_w, bar_h), 0, 0, cv::INTER_NEAREST);
    ramp_big.copyTo(img(cv::Rect(bar_x, bar_top, bar_w, bar_h)));
    cv::rectangle(img, cv::Rect(bar_x, bar_top, bar_w, bar_h), kText, 1);
    const bool indicator = result.method == risk::RiskMethod::kSetBased;
    const double top = has_risk ? vmax : (indicator ? 1.0 : 0.0);
    for (int i = 0; i <= 4; ++i) {
      const int y = bar_top + (bar_h - 1) * (4 - i) / 4;
      cv::line(img, cv::Point(bar_x + bar_w, y), cv::Point(bar_x + bar_w + 4, y), kText, 1);
      cv::putText(img, fmt(top >= 100.0 ? "%.0f" : "%.3g", top * i / 4.0),
                  cv::Point(bar_x + bar_w + 6, y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.33, kText, 1,
                  cv::LINE_AA);
    }
    cv::putText(img, indicator ? "reach [0/1]" : "risk r=o*w", cv::Point(x0 + 4, title_h + 12),
                cv::FONT_HERSHEY_SIMPLEX, 0.33, kText, 1, cv::LINE_AA);
    cv::putText(img, indicator ? "" : "[m^2/s]", cv::Point(x0 + 4, bar_top + bar_h + 16),
                cv::FONT_HERSHEY_SIMPLEX, 0.33, kText, 1, cv::LINE_AA);
  }
  if (title_h > 0) {
    std::string title = overlay.title;
    if (title.empty()) {
      title = std::string(risk::toString(result.method)) + "  max risk " + fmt("%.3g", vmax) +
              "  |  " + std::to_string(result.dynamic_pvs.size()) + " PVS" +
              (result.static_pvs ? ", stop at s=" + fmt("%.1f m", result.static_pvs->stop_route_s_m)
                                 : std::string());
    }
    cv::putText(img, title, cv::Point(6, title_h - 9), cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1,
                cv::LINE_AA);
  }

  RgbImage out;
  out.width = img.cols;
  out.height = img.rows;
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  out.rgb.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
  return out;
}

std::vector<std::uint8_t> renderHeatmapRgb(const VisibilityGrid& visibility, const FloatGrid& risk,
                                           const risk::RiskResult& result, const LaneMap& map,
                                           const Route& route, const risk::EgoState& ego,
                                           const HeatmapOverlay& overlay,
                                           const HeatmapOptions& options, int* width, int* height) {
  RgbImage img = renderHeatmap(visibility, risk, result, map, route, ego, overlay, options);
  if (width != nullptr) {
    *width = img.width;
  }
  if (height != nullptr) {
    *height = img.height;
  }
  return std::move(img.rgb);
}

void writePng(const RgbImage& image, const std::string& path) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw IoError(path + ": cannot write PNG (" + e.what() + ")");
  }
  if (!ok) {
    throw IoError(path + ": cannot write PNG");
  }
}

void writeHeatmapPng(const VisibilityGrid& visibility, const FloatGrid& risk,
                     const risk::RiskResult& result, const LaneMap& map, const Route& route,
                     const risk::EgoState& ego, const HeatmapOverlay& overlay,
                     const HeatmapOptions& options, const std::string& path) {
  writePng(renderHeatmap(visibility, risk, result, map, route, ego, overlay, options), path);
}

void writeHeatmapPng(const HeatmapScene& scene, const std::string& path) {
  if (scene.visibility == nullptr || scene.risk == nullptr || scene.result == nullptr ||
      scene.map == nullptr || scene.route == nullptr) {
    throw InvalidArgument("writeHeatmapPng: HeatmapScene has a null member (" + path + ")");
  }
  HeatmapOverlay overlay = scene.overlay;
  if (!scene.title.empty()) {
    overlay.title = scene.title;
  }
  writeHeatmapPng(*scene.visibility, *scene.risk, *scene.result, *scene.map, *scene.route,
                  scene.ego, overlay, scene.options, path);
}

void writeFloatTiff(const FloatGrid& grid, const std::string& path) {
  const GridGeometry& g = grid.geometry;
  if (grid.values.size() != g.cellCount() || g.width <= 0 || g.height <= 0) {
    throw IoError(path + ": cannot write an empty or inconsistent float raster");
  }
  cv::Mat m(g.height, g.width, CV_32FC1);
  for (int y = 0; y < g.height; ++y) {
    const float* src = grid.values.data() + static_cast<std::size_t>(y) * g.width;
    std::copy(src, src + g.width, m.ptr<float>(g.height - 1 - y));  // +y up
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception& e) {
    throw IoError(path + ": cannot write TIFF (" + e.what() + ")");
  }
  if (!ok) {
    throw IoError(path + ": cannot write TIFF");
  }
}

}  // namespace srq::services

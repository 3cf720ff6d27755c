#include "srq/services/heatmap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/mapping/codecs.hpp"
#include "srq/mapping/opencv_logging.hpp"
#include "srq/mapping/png_write.hpp"
#include "srq/mapping/tiff_write.hpp"

namespace srq::services {
namespace {

[[maybe_unused]] const bool kOpenCvQuietAtStart = mapping::quietOpenCvLogging();

cv::Scalar bgr(Rgb c) {
  return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
}
cv::Vec3b bgrVec(Rgb c) { return {c.b, c.g, c.r}; }

/// Occluded in the pictures: every cell neither occupied nor visible (unknown is not free).
bool hiddenCell(CellState s) { return s != CellState::kOccupied && s != CellState::kVisible; }
/// A cell's colour in every picture (the hatching of hidden cells is drawn over it).
Rgb stateColour(CellState s) {
  return s == CellState::kOccupied  ? palette::kOccupied
         : s == CellState::kVisible ? palette::kVisible
                                    : palette::kOccluded;
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kSmall = 0.4;    // labels, legend, ticks
constexpr double kTitle = 0.5;    // title line (shrunk to fit)
constexpr int kLegendRowPx = 17;  // [px] legend row pitch
constexpr int kSwatchW = 26;      // [px]
constexpr int kSwatchH = 11;      // [px]
constexpr int kLinePx = 15;       // [px] pitch of the lines under the colour bar

bool sameGeometry(const GridGeometry& a, const GridGeometry& b) {
  return a.width == b.width && a.height == b.height &&
         std::abs(a.resolution_m - b.resolution_m) < 1e-12 &&
         (a.origin_m - b.origin_m).norm() < 1e-9;
}

class Canvas {
 public:
  Canvas(GridGeometry g, int ppc, int title_h) : g_(std::move(g)), k_(ppc), title_h_(title_h) {}
  cv::Point2d pxd(const Position2d& p) const {
    const double cx = (p.x() - g_.origin_m.x()) / g_.resolution_m * k_;
    const double cy = title_h_ + (g_.height - (p.y() - g_.origin_m.y()) / g_.resolution_m) * k_;
    // Clamp far-away points so that OpenCV's fixed-point drawing never overflows.
    return {std::clamp(cx, -1e5, 1e5), std::clamp(cy, -1e5, 1e5)};
  }
  cv::Point px(const Position2d& p) const {
    const cv::Point2d d = pxd(p);
    return {static_cast<int>(std::lround(d.x)), static_cast<int>(std::lround(d.y))};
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

/// A risk value for a tick or a caption: no trailing zeros, at most 3 significant digits below
/// 1000.
std::string riskText(double v) {
  if (v == 0.0) {
    return "0";
  }
  return std::abs(v) >= 1000.0 ? formatted("%.0f", v) : formatted("%.3g", v);
}

cv::Size textSize(const std::string& text, double scale) {
  int base = 0;
  return cv::getTextSize(text, kFont, scale, 1, &base);
}

void putText(cv::Mat& img, const std::string& text, cv::Point baseline_left, double scale,
             Rgb colour = palette::kText) {
  cv::putText(img, text, baseline_left, kFont, scale, bgr(colour), 1, cv::LINE_AA);
}

cv::Rect rect(const PixelBox& b) { return {b.x, b.y, b.width, b.height}; }

PixelBox inflate(const PixelBox& b, int m) {
  return {b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m};
}

/// Colour bar ticks: a step of 1, 2, 2.5 or 5 x 10^k giving 4 to 7 ticks from 0; the top is the
/// first tick at or above vmax (or vmax itself when the caller fixed the scale).
std::vector<double> niceTicks(double vmax, bool fixed_top, double* top) {
  const double raw = vmax / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw * (1.0 - 1e-9)) {
      step = m * mag;
      break;
    }
  }
  *top = fixed_top ? vmax : std::ceil(vmax / step - 1e-9) * step;
  std::vector<double> ticks;
  for (int i = 0; i * step <= *top * (1.0 + 1e-9); ++i) {
    ticks.push_back(i * step);
  }
  return ticks;
}

/// The risk overlay: a coloured filter of strength a over the raster's colour.
void filter(cv::Vec3b& px, const cv::Vec3b& colour, double a) {
  for (int ch = 0; ch < 3; ++ch) {
    px[ch] = static_cast<uchar>(std::lround(px[ch] * ((1.0 - a) + a * colour[ch] / 255.0)));
  }
}

/// Where the ego's lines go (shared by the layout and the drawing).
struct EgoShape {
  std::vector<cv::Point> box;
  cv::Point centre, front, tip;
};

EgoShape egoShape(const Canvas& canvas, const risk::EgoState& ego) {
  const Vector2d f(std::cos(ego.yaw_rad), std::sin(ego.yaw_rad));
  const Vector2d l(-f.y(), f.x());
  const double hl = 0.5 * ego.length_m;
  const double hw = 0.5 * ego.width_m;
  const Position2d& p = ego.position_m;
  EgoShape e;
  e.box = {canvas.px(p + hl * f + hw * l), canvas.px(p + hl * f - hw * l),
           canvas.px(p - hl * f - hw * l), canvas.px(p - hl * f + hw * l)};
  e.centre = canvas.px(p);
  e.front = canvas.px(p + hl * f);
  e.tip = canvas.px(p + (hl + 1.0) * f);
  return e;
}

/// A speed-limit or stop mark across the route at s: the tick's end points.
struct RouteTick {
  cv::Point a, b;  // left end (+n), right end (-n)
};

RouteTick routeTick(const Canvas& canvas, const Route& route, double s) {
  const Position2d c = route.path().pointAt(s);
  const Vector2d t = route.path().tangentAt(s);
  const Vector2d n(-t.y(), t.x());
  const double hw = 0.5 * route.widthAt(s);
  return {canvas.px(c + hw * n), canvas.px(c - hw * n)};
}

/// Places a label next to a route tick: on either side of the route, at growing distances, then
/// shifted along the route; the first box that stays on the map and clear of the ego and of the
/// labels placed before wins. Returns false when nothing fits.
bool placeLabel(const std::string& text, const RouteTick& tick, const PixelBox& map_box,
                const PixelBox& ego_box, const std::vector<HeatmapLabel>& placed,
                HeatmapLabel* out) {
  const cv::Size ts = textSize(text, kSmall);
  const int w = ts.width + 6;
  const int h = ts.height + 8;
  cv::Point2d u(tick.b.x - tick.a.x, tick.b.y - tick.a.y);  // across the route, right side
  const double len = std::hypot(u.x, u.y);
  u = len > 1e-9 ? u * (1.0 / len) : cv::Point2d(0.0, 1.0);
  const cv::Point2d along(-u.y, u.x);
  const double extent = 0.5 * (std::abs(u.x) * w + std::abs(u.y) * h);
  const PixelBox ego_keep = inflate(ego_box, 4);
  const PixelBox map_keep = inflate(map_box, -2);
  for (const double shift : {0.0, 30.0, -30.0, 60.0, -60.0}) {
    for (const double gap : {4.0, 14.0, 28.0, 46.0}) {
      for (const int side : {1, -1}) {
        const cv::Point end = side > 0 ? tick.b : tick.a;
        const cv::Point2d c = cv::Point2d(end) + u * (side * (gap + extent)) + along * shift;
        const PixelBox box{static_cast<int>(std::lround(c.x - 0.5 * w)),
                           static_cast<int>(std::lround(c.y - 0.5 * h)), w, h};
        if (!box.inside(map_keep) || box.intersects(ego_keep)) {
          continue;
        }
        bool free = true;
        for (const HeatmapLabel& o : placed) {
          free = free && !box.intersects(inflate(o.box, 3));
        }
        if (free) {
          out->text = text;
          out->box = box;
          out->anchor_x = end.x;
          out->anchor_y = end.y;
          return true;
        }
      }
    }
  }
  return false;
}

std::vector<LegendRow> legendRows() {
  using S = LegendRow::Swatch;
  return {{S::kVisible, "visible", {}},
          {S::kOccluded, "occluded", {}},
          {S::kOccupied, "occupied", {}},
          {S::kEgo, "ego", {}},
          {S::kRoute, "route", {}},
          {S::kLane, "lane centerline", {}},
          {S::kDynamicNodes, "dyn. node rel./not", {}},
          {S::kStaticNodes, "static node rel./not", {}},
          {S::kPvs, "phantom vehicles (PVS)", {}},
          {S::kPpz, "phantom peds (PPZ)", {}},
          {S::kStop, "stop point", {}},
          {S::kLimit, "speed limit [m/s]", {}}};
}

/// Darkens the pixels of the stripe pattern inside r where mask (CV_8UC1, same size as img, or
/// empty for "everywhere") is set. The pattern is fixed in image coordinates.
void hatch(cv::Mat& img, const cv::Rect& r, const cv::Mat& mask) {
  // Only every kHatchPeriodPx-th pixel of a row is on a stripe, and the darkened value depends on
  // the channel value alone: visit the stripe pixels and look the result up (the same lround as
  // per pixel, computed once per value).
  static const std::array<uchar, 256> darken = [] {
    std::array<uchar, 256> t{};
    for (int v = 0; v < 256; ++v) {
      t[v] = static_cast<uchar>(std::lround(palette::kHatchDarken * v));
    }
    return t;
  }();
  constexpr int period = palette::kHatchPeriodPx;
  for (int y = r.y; y < r.y + r.height; ++y) {
    // First x >= r.x with (x + y) % period == 0 (x + y >= 0 inside an image).
    const int x0 = r.x + (period - (r.x + y) % period) % period;
    auto* row = img.ptr<cv::Vec3b>(y);
    const uchar* mrow = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = x0; x < r.x + r.width; x += period) {
      if (mrow != nullptr && mrow[x] == 0) {
        continue;
      }
      cv::Vec3b& p = row[x];
      for (int ch = 0; ch < 3; ++ch) {
        p[ch] = darken[p[ch]];
      }
    }
  }
}

void drawNode(cv::Mat& img, cv::Point c, int r, bool is_static, bool relevant) {
  const cv::Scalar col = bgr(is_static ? palette::kStaticNode : palette::kDynamicNode);
  const cv::Scalar white = bgr(palette::kBackground);
  if (is_static) {
    const cv::Rect sq(c.x - r, c.y - r, 2 * r + 1, 2 * r + 1);
    if (relevant) {
      cv::rectangle(img, sq, col, cv::FILLED);
      cv::rectangle(img, sq, white, 1);
    } else {
      cv::rectangle(img, sq, col, 2);
    }
  } else if (relevant) {
    cv::circle(img, c, r, col, cv::FILLED, cv::LINE_AA);
    cv::circle(img, c, r, white, 1, cv::LINE_AA);
  } else {
    cv::circle(img, c, r, col, 2, cv::LINE_AA);
  }
}

void drawEgo(cv::Mat& img, const EgoShape& e) {
  cv::fillConvexPoly(img, e.box, bgr(palette::kEgo), cv::LINE_AA);
  cv::polylines(img, e.box, true, bgr(palette::kBackground), 1, cv::LINE_AA);
  cv::line(img, e.centre, e.front, bgr(palette::kBackground), 2, cv::LINE_AA);
  cv::line(img, e.front, e.tip, bgr(palette::kEgo), 2, cv::LINE_AA);
}

void drawLabel(cv::Mat& img, const HeatmapLabel& l, Rgb colour) {
  const cv::Rect r = rect(l.box);
  // Leader line from the tick to the nearest point of the box (when the label sits apart).
  const cv::Point near(std::clamp(l.anchor_x, r.x, r.x + r.width - 1),
                       std::clamp(l.anchor_y, r.y, r.y + r.height - 1));
  cv::line(img, {l.anchor_x, l.anchor_y}, near, bgr(colour), 1, cv::LINE_AA);
  cv::rectangle(img, r, bgr(palette::kBackground), cv::FILLED);
  cv::rectangle(img, r, bgr(colour), 1);
  putText(img, l.text, {r.x + 3, r.y + r.height - 5}, kSmall, colour);
}

void drawSwatch(cv::Mat& img, const LegendRow& row) {
  using S = LegendRow::Swatch;
  const cv::Rect r = rect(row.swatch_box);
  const cv::Point mid(r.x + r.width / 2, r.y + r.height / 2);
  const cv::Point left(r.x + 1, mid.y);
  const cv::Point right(r.x + r.width - 2, mid.y);
  switch (row.swatch) {
    case S::kVisible:
    case S::kOccluded:
    case S::kOccupied: {
      const Rgb c = row.swatch == S::kVisible    ? palette::kVisible
                    : row.swatch == S::kOccluded ? palette::kOccluded
                                                 : palette::kOccupied;
      cv::rectangle(img, r, bgr(c), cv::FILLED);
      if (row.swatch == S::kOccluded) {
        hatch(img, r, cv::Mat());
      }
      cv::rectangle(img, rect(inflate(row.swatch_box, 1)), bgr(palette::kText), 1);
      break;
    }
    case S::kEgo: {
      const EgoShape e{{{r.x + 2, r.y},
                        {r.x + r.width - 6, r.y},
                        {r.x + r.width - 6, r.y + r.height - 1},
                        {r.x + 2, r.y + r.height - 1}},
                       {r.x + 10, mid.y},
                       {r.x + r.width - 6, mid.y},
                       {r.x + r.width - 1, mid.y}};
      drawEgo(img, e);
      break;
    }
    case S::kRoute:
      cv::line(img, left, right, bgr(palette::kRoute), 4, cv::LINE_AA);
      break;
    case S::kLane:
      cv::line(img, left, right, bgr(palette::kLane), 1, cv::LINE_AA);
      break;
    case S::kDynamicNodes:
    case S::kStaticNodes:
      drawNode(img, {r.x + 6, mid.y}, 4, row.swatch == S::kStaticNodes, true);
      drawNode(img, {r.x + 19, mid.y}, 4, row.swatch == S::kStaticNodes, false);
      break;
    case S::kPvs:
      cv::line(img, left, {right.x - 9, mid.y}, bgr(palette::kPvs), 3, cv::LINE_AA);
      cv::line(img, {right.x - 6, mid.y - 4}, {right.x + 1, mid.y + 4}, bgr(palette::kPvs), 2,
               cv::LINE_AA);
      cv::line(img, {right.x - 6, mid.y + 4}, {right.x + 1, mid.y - 4}, bgr(palette::kPvs), 2,
               cv::LINE_AA);
      break;
    case S::kPpz:
      for (int x = r.x + 2; x < r.x + r.width - 2; x += 5) {
        cv::line(img, {x, r.y + r.height - 1}, {x + 4, r.y}, bgr(palette::kPpz), 1, cv::LINE_8);
      }
      break;
    case S::kStop:
      cv::line(img, {mid.x, r.y - 1}, {mid.x, r.y + r.height}, bgr(palette::kStop), 4, cv::LINE_AA);
      cv::line(img, left, right, bgr(palette::kRoute), 2, cv::LINE_AA);
      cv::line(img, {mid.x, r.y - 1}, {mid.x, r.y + r.height}, bgr(palette::kStop), 4, cv::LINE_AA);
      break;
    case S::kLimit:
      cv::line(img, left, right, bgr(palette::kRoute), 2, cv::LINE_AA);
      cv::line(img, {mid.x, r.y - 1}, {mid.x, r.y + r.height}, bgr(palette::kLimit), 2,
               cv::LINE_AA);
      break;
  }
}

/// Lays the legend rows out from (x, y) downwards; returns the box they take.
PixelBox layoutLegend(std::vector<LegendRow>& rows, int x, int y, int width) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].swatch_box = {x, y + static_cast<int>(i) * kLegendRowPx + 3, kSwatchW, kSwatchH};
  }
  return {x, y, width, static_cast<int>(rows.size()) * kLegendRowPx};
}

void drawLegend(cv::Mat& img, const std::vector<LegendRow>& rows) {
  for (const LegendRow& row : rows) {
    drawSwatch(img, row);
    putText(img, row.text, {row.swatch_box.x + kSwatchW + 6, row.swatch_box.y + kSwatchH - 1},
            kSmall);
  }
}

/// Fits the title into width px (smaller font down to 0.3, then cut).
void drawTitle(cv::Mat& img, std::string title, int width, int height) {
  double scale = kTitle;
  while (scale > 0.3 && textSize(title, scale).width > width - 12) {
    scale -= 0.025;
  }
  while (title.size() > 4 && textSize(title, scale).width > width - 12) {
    title = title.substr(0, title.size() - 4) + "...";
  }
  putText(img, title, {6, height - 9}, scale);
}

void checkInputs(const VisibilityGrid& visibility, const FloatGrid& risk,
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
}

// Panel geometry (right of the map).
constexpr int kPanelPad = 10;     // [px]
constexpr int kBarTop = 30;       // [px] below the title: room for the bar's caption
constexpr int kBarW = 18;         // [px]
constexpr int kBarMinH = 100;     // [px]
constexpr int kBarMaxH = 420;     // [px]
constexpr int kCaptionLines = 3;  // map max, route max, threshold
constexpr int kLegendGap = 14;    // [px]

int legendHeight(const HeatmapOptions& o) {
  return o.draw_legend ? kLegendGap + static_cast<int>(legendRows().size()) * kLegendRowPx : 0;
}

int panelFixedHeight(const HeatmapOptions& o) {
  return kBarTop + 10 + kCaptionLines * kLinePx + legendHeight(o) + kPanelPad;
}

}  // namespace

Rgb RgbImage::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width || y >= height) {
    throw InvalidArgument("RgbImage::at(" + std::to_string(x) + ", " + std::to_string(y) +
                          ") outside a " + std::to_string(width) + " x " + std::to_string(height) +
                          " image");
  }
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

std::optional<FieldError> HeatmapOptions::Validate() const {
  if (pixels_per_cell < 1 || pixels_per_cell > 16) {
    return FieldError{"pixels_per_cell", "must be in [1, 16]"};
  }
  if (!std::isfinite(risk_max)) {
    return FieldError{"risk_max", "must be finite"};
  }
  if (!(risk_min_visible >= 0.0) || !std::isfinite(risk_min_visible)) {
    return FieldError{"risk_min_visible", "must be finite and >= 0"};
  }
  if (!(risk_threshold_fraction >= 0.0 && risk_threshold_fraction < 1.0)) {
    return FieldError{"risk_threshold_fraction", "must be in [0, 1)"};
  }
  if (!(risk_alpha >= 0.0 && risk_alpha <= 1.0)) {
    return FieldError{"risk_alpha", "must be in [0, 1]"};
  }
  if (colorbar_width_px < 0 || title_height_px < 0) {
    return FieldError{"panel", "sizes must be >= 0"};
  }
  return std::nullopt;
}

HeatmapLayout heatmapLayout(const VisibilityGrid& visibility, const FloatGrid& risk,
                            const risk::RiskResult& result, const LaneMap& /*map*/,
                            const Route& route, const risk::EgoState& ego,
                            const HeatmapOverlay& overlay, const HeatmapOptions& options) {
  checkInputs(visibility, risk, options);
  const GridGeometry& g = visibility.geometry;
  const int k = options.pixels_per_cell;
  HeatmapLayout L;
  const int title_h = options.title_height_px;
  L.map = {0, title_h, g.width * k, g.height * k};
  const bool panel = options.colorbar_width_px > 0;
  const int panel_h = panel ? panelFixedHeight(options) + kBarMinH : 0;
  L.width = L.map.width + options.colorbar_width_px;
  L.height = title_h + std::max(L.map.height, panel_h);
  L.title = {0, 0, L.width, title_h};

  // Risk scale: the risk shown is the whole map's (every cell is drawn).
  for (float v : risk.values) {
    L.risk_max = std::max(L.risk_max, static_cast<double>(v));
  }
  for (double v : result.route_profile.risk) {
    L.route_risk_max = std::max(L.route_risk_max, v);
  }
  const double scale_max = options.risk_max > 0.0 ? options.risk_max : L.risk_max;
  if (scale_max > options.risk_min_visible) {
    L.ticks = niceTicks(scale_max, options.risk_max > 0.0, &L.colorbar_top);
    L.threshold =
        std::max(options.risk_min_visible, options.risk_threshold_fraction * L.colorbar_top);
  } else {
    L.colorbar_top = 0.0;
    L.threshold = options.risk_min_visible;
  }

  if (panel) {
    const int x0 = L.map.width + kPanelPad;
    const int bar_h =
        std::clamp(L.height - title_h - panelFixedHeight(options), kBarMinH, kBarMaxH);
    L.colorbar = {x0, title_h + kBarTop, kBarW, bar_h};
    if (options.draw_legend) {
      L.legend_rows = legendRows();
      L.legend = layoutLegend(L.legend_rows, x0,
                              L.colorbar.y + bar_h + 10 + kCaptionLines * kLinePx + kLegendGap,
                              options.colorbar_width_px - 2 * kPanelPad);
    }
  }

  const Canvas canvas(g, k, title_h);
  const EgoShape e = egoShape(canvas, ego);
  {
    std::vector<cv::Point> pts = e.box;
    pts.push_back(e.tip);
    const cv::Rect r = cv::boundingRect(pts);
    L.ego = inflate({r.x, r.y, r.width, r.height}, 2);  // line width and anti-aliasing
  }
  L.node_radius_px = std::max(3, static_cast<int>(std::lround(0.6 * canvas.pxPerMeter())));
  if (options.draw_zones && result.static_pvs) {
    const double s = result.static_pvs->stop_route_s_m;
    HeatmapLabel l;
    if (s >= 0.0 && s <= route.length_m() &&
        placeLabel("STOP", routeTick(canvas, route, s), L.map, L.ego, L.labels, &l)) {
      l.route_s_m = s;
      L.labels.push_back(l);
    }
  }
  for (const auto& [s, v] : overlay.speed_limits) {
    if (s < 0.0 || s > route.length_m() || !std::isfinite(v)) {
      continue;
    }
    HeatmapLabel l;
    if (placeLabel(formatted("%.1f m/s", v), routeTick(canvas, route, s), L.map, L.ego, L.labels,
                   &l)) {
      l.route_s_m = s;
      L.labels.push_back(l);
    }
  }
  return L;
}

namespace {

/// The risk overlay's colouring: above the threshold a cell's colour is filtered by the risk
/// colour (the colour carries the value, the lightness the visibility state).
struct RiskTint {
  bool has_risk;
  double threshold;
  double span;
  double alpha;

  RiskTint(const HeatmapLayout& L, const HeatmapOptions& options)
      : has_risk(L.colorbar_top > 0.0),
        threshold(L.threshold),
        span(std::max(1e-12, L.colorbar_top - L.threshold)),
        alpha(options.risk_alpha) {}

  void apply(cv::Vec3b& px, double v) const {
    if (has_risk && v > threshold) {
      const cv::Vec3b rc = bgrVec(palette::riskColour((v - threshold) / span));
      filter(px, rc, alpha);
    }
  }
};

/// Raster and risk overlay, one pixel per cell, rows flipped (+y up), scaled into the map area
/// and occluded cells hatched. Risk is never drawn over occupied cells: an obstacle stays an
/// obstacle whatever the risk painted around it.
void drawRaster(cv::Mat& img, const VisibilityGrid& visibility, const FloatGrid& risk,
                const HeatmapLayout& L, const RiskTint& tint) {
  const GridGeometry& g = visibility.geometry;
  cv::Mat base(g.height, g.width, CV_8UC3);
  cv::Mat occluded(g.height, g.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < g.height; ++y) {
    const int row = g.height - 1 - y;
    for (int x = 0; x < g.width; ++x) {
      const CellIndex c(x, y);
      const CellState s = visibility.at(c);
      cv::Vec3b px = bgrVec(stateColour(s));
      occluded.at<uchar>(row, x) = hiddenCell(s) ? 255 : 0;
      if (s != CellState::kOccupied) {
        tint.apply(px, risk.at(c));
      }
      base.at<cv::Vec3b>(row, x) = px;
    }
  }
  const cv::Rect map_rect = rect(L.map);
  cv::Mat big;
  cv::resize(base, big, map_rect.size(), 0, 0, cv::INTER_NEAREST);
  big.copyTo(img(map_rect));
  cv::Mat occ_big;
  cv::resize(occluded, occ_big, map_rect.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat mask(img.rows, img.cols, CV_8UC1, cv::Scalar(0));
  occ_big.copyTo(mask(map_rect));
  hatch(img, map_rect, mask);
}

/// Pedestrian zones, dynamic PVS (occluded lane pieces and a cross at the conflict) and the
/// static PVS's stop line.
void drawZones(cv::Mat& img, const Canvas& canvas, const risk::RiskResult& result,
               const LaneMap& map, const Route& route, int k) {
  for (const risk::PedestrianLine& line : result.ppz.lines) {
    for (const risk::PedestrianRun& run : line.runs) {
      cv::line(img, canvas.px(line.pointAt(run.u_start_m)), canvas.px(line.pointAt(run.u_end_m)),
               bgr(palette::kPpz), 1, cv::LINE_8);
    }
  }
  for (const risk::DynamicPvs& pvs : result.dynamic_pvs) {
    for (const risk::LanePiece& pc : pvs.occluded_pieces) {
      if (const Lane* lane = map.find(pc.lane_id)) {
        drawPolyline(img, canvas, lane->centerline, pc.lane_s0_m, pc.lane_s1_m, bgr(palette::kPvs),
                     std::max(3, k + 1));
      }
    }
    const cv::Point c = canvas.px(pvs.conflict_position_m);
    const int r = std::max(4, 2 * k);
    cv::line(img, c + cv::Point(-r, -r), c + cv::Point(r, r), bgr(palette::kPvs), 2, cv::LINE_AA);
    cv::line(img, c + cv::Point(-r, r), c + cv::Point(r, -r), bgr(palette::kPvs), 2, cv::LINE_AA);
  }
  if (result.static_pvs) {
    const RouteTick t = routeTick(canvas, route, result.static_pvs->stop_route_s_m);
    cv::line(img, t.a, t.b, bgr(palette::kStop), std::max(3, k + 1), cv::LINE_AA);
  }
}

/// The lanes whose centerline comes within reach of the picture (img_w x img_h pixels over
/// raster g at k pixels per cell, the title above), in map order. The spatial index's query keeps
/// a frame's drawing to the lanes around it: drawing every lane of a city-sized map would cost
/// each frame time in proportion to the map. The disc circumscribes the whole image, plus three
/// cells for the line's width and anti-aliasing, so every lane that could touch a pixel is drawn,
/// in the same order as before, and the picture is unchanged.
std::vector<const Lane*> lanesInPicture(const LaneMap& map, const GridGeometry& g, int k,
                                        int title_h, int img_w, int img_h) {
  const double m_per_px = g.resolution_m / k;
  // Image corners in the map frame (inverse of Canvas::pxd): x right, y up from the raster.
  const Position2d lo(g.origin_m.x(),
                      g.origin_m.y() + g.height * g.resolution_m - (img_h - title_h) * m_per_px);
  const Position2d hi(g.origin_m.x() + img_w * m_per_px,
                      g.origin_m.y() + g.height * g.resolution_m + title_h * m_per_px);
  const Position2d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm() + 3.0 * g.resolution_m;
  std::vector<const Lane*> out;
  for (const LaneId id : map.lanesNear(centre, radius)) {
    out.push_back(&map.at(id));
  }
  // Pointers into map.lanes(): ascending is map order.
  std::sort(out.begin(), out.end(), std::less<>());
  return out;
}

/// The map area's drawing over the raster: lanes, route, zones, speed-limit ticks, nodes, the
/// ego and the route labels.
void drawMapOverlay(cv::Mat& img, const HeatmapLayout& L, const GridGeometry& g,
                    const risk::RiskResult& result, const LaneMap& map, const Route& route,
                    const risk::EgoState& ego, const HeatmapOverlay& overlay,
                    const HeatmapOptions& options) {
  const int k = options.pixels_per_cell;
  const Canvas canvas(g, k, options.title_height_px);
  const int thin = std::max(1, k / 2);
  if (options.draw_lanes) {
    for (const Lane* lane :
         lanesInPicture(map, g, k, options.title_height_px, img.cols, img.rows)) {
      drawPolyline(img, canvas, lane->centerline, 0.0, lane->centerline.length_m(),
                   bgr(palette::kLane), thin);
    }
  }
  drawPolyline(img, canvas, route.path(), 0.0, route.length_m(), bgr(palette::kRoute),
               std::max(2, k));
  if (options.draw_zones) {
    drawZones(img, canvas, result, map, route, k);
  }
  for (const auto& [s, v] : overlay.speed_limits) {
    if (s < 0.0 || s > route.length_m() || !std::isfinite(v)) {
      continue;
    }
    const RouteTick t = routeTick(canvas, route, s);
    cv::line(img, t.a, t.b, bgr(palette::kLimit), 2, cv::LINE_AA);
  }
  if (options.draw_nodes) {
    for (const risk::IntersectingNode& n : result.nodes) {
      drawNode(img, canvas.px(n.position_m), L.node_radius_px, n.is_static, n.is_relevant);
    }
  }
  drawEgo(img, egoShape(canvas, ego));
  for (const HeatmapLabel& l : L.labels) {
    drawLabel(img, l, l.text == "STOP" ? palette::kStop : palette::kLimit);
  }
}

/// The colour bar's ticks and, under it, the map and route maxima and the threshold (or that
/// the frame has no risk).
void drawColourBarText(cv::Mat& img, const HeatmapLayout& L, const RiskTint& tint, int x0) {
  const cv::Rect bar = rect(L.colorbar);
  auto yOf = [&](double v) {
    return bar.y + static_cast<int>(std::lround((bar.height - 1) * (1.0 - v / L.colorbar_top)));
  };
  const int tx = bar.x + bar.width + 4;
  const int line_y = bar.y + bar.height + 10 + kLinePx - 4;
  if (!tint.has_risk) {
    const std::string none = "no risk";
    const cv::Size ts = textSize(none, kSmall);
    putText(img, none, {tx + 3, bar.y + bar.height / 2 + ts.height / 2}, kSmall);
    putText(img, "no risk in this frame", {x0 + kPanelPad, line_y}, kSmall);
    return;
  }
  for (double t : L.ticks) {
    const int y = yOf(t);
    cv::line(img, {bar.x + bar.width, y}, {tx, y}, bgr(palette::kText), 1);
    putText(img, riskText(t), {tx + 3, y + 4}, kSmall);
  }
  // Maxima marked on the bar's left edge, spelled out under it.
  for (const double m : {L.risk_max, L.route_risk_max}) {
    if (m > 0.0 && m <= L.colorbar_top) {
      const int y = yOf(m);
      cv::line(img, {bar.x - 6, y}, {bar.x + bar.width / 2, y}, bgr(palette::kText), 1);
    }
  }
  putText(img, "map max " + riskText(L.risk_max), {x0 + kPanelPad, line_y}, kSmall);
  putText(img, "route max " + riskText(L.route_risk_max), {x0 + kPanelPad, line_y + kLinePx},
          kSmall);
  putText(img, "< " + riskText(L.threshold) + " not drawn", {x0 + kPanelPad, line_y + 2 * kLinePx},
          kSmall);
}

/// The panel right of the map: caption, colour bar with its text, legend.
void drawPanel(cv::Mat& img, const HeatmapLayout& L, const RiskTint& tint,
               const risk::RiskResult& result, const HeatmapOptions& options) {
  const int title_h = options.title_height_px;
  const int x0 = L.map.width;
  cv::rectangle(img, cv::Rect(x0, title_h, options.colorbar_width_px, L.height - title_h),
                bgr(palette::kBackground), cv::FILLED);
  cv::line(img, {x0, title_h}, {x0, L.height - 1}, bgr(palette::kGrid), 1);
  const bool indicator = result.method == risk::RiskMethod::kSetBased;
  putText(img, indicator ? "reachable [0/1]" : "risk r = o*w [m^2/s]",
          {x0 + kPanelPad, title_h + 18}, kSmall);
  const cv::Rect bar = rect(L.colorbar);
  // The bar shows what a visible cell looks like at each risk: the raster's colour below the
  // threshold, the overlay above.
  for (int i = 0; i < bar.height; ++i) {
    const double v = L.colorbar_top * (bar.height - 1 - i) / std::max(1, bar.height - 1);
    cv::Vec3b px = bgrVec(palette::kVisible);
    tint.apply(px, v);
    img(cv::Rect(bar.x, bar.y + i, bar.width, 1)).setTo(cv::Scalar(px[0], px[1], px[2]));
  }
  cv::rectangle(img, rect(inflate(L.colorbar, 1)), bgr(palette::kText), 1);
  drawColourBarText(img, L, tint, x0);
  if (options.draw_legend) {
    drawLegend(img, L.legend_rows);
  }
}

/// The overlay's title, or one summarising the result.
std::string heatmapTitle(const HeatmapLayout& L, const risk::RiskResult& result,
                         const HeatmapOverlay& overlay) {
  if (!overlay.title.empty()) {
    return overlay.title;
  }
  return std::string(risk::toString(result.method)) + "  max risk " + riskText(L.risk_max) +
         " (route " + riskText(L.route_risk_max) + ")  |  " +
         std::to_string(result.dynamic_pvs.size()) + " PVS" +
         (result.static_pvs
              ? ", stop at s=" + formatted("%.1f m", result.static_pvs->stop_route_s_m)
              : std::string());
}

RgbImage toRgbImage(const cv::Mat& bgr_img) {
  RgbImage out;
  out.width = bgr_img.cols;
  out.height = bgr_img.rows;
  cv::Mat rgb;
  cv::cvtColor(bgr_img, rgb, cv::COLOR_BGR2RGB);
  out.rgb.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
  return out;
}

}  // namespace

RgbImage renderHeatmap(const VisibilityGrid& visibility, const FloatGrid& risk,
                       const risk::RiskResult& result, const LaneMap& map, const Route& route,
                       const risk::EgoState& ego, const HeatmapOverlay& overlay,
                       const HeatmapOptions& options) {
  const HeatmapLayout L =
      heatmapLayout(visibility, risk, result, map, route, ego, overlay, options);
  cv::Mat img(L.height, L.width, CV_8UC3, bgr(palette::kBackground));
  const RiskTint tint(L, options);
  drawRaster(img, visibility, risk, L, tint);
  drawMapOverlay(img, L, visibility.geometry, result, map, route, ego, overlay, options);
  // Panels drawn last (over anything that spilled outside the map area).
  cv::rectangle(img, rect(L.title), bgr(palette::kBackground), cv::FILLED);
  if (options.colorbar_width_px > 0) {
    drawPanel(img, L, tint, result, options);
  }
  if (options.title_height_px > 0) {
    drawTitle(img, heatmapTitle(L, result, overlay), L.width, options.title_height_px);
  }
  return toRgbImage(img);
}

RgbImage renderVisibility(const VisibilityGrid& visibility, int pixels_per_cell) {
  const GridGeometry& g = visibility.geometry;
  if (pixels_per_cell < 1 || pixels_per_cell > 16) {
    throw InvalidArgument("renderVisibility: pixels_per_cell must be in [1, 16]");
  }
  if (visibility.cells.size() != g.cellCount() || g.width <= 0 || g.height <= 0) {
    throw InvalidArgument("renderVisibility: empty or inconsistent visibility raster");
  }
  const int k = pixels_per_cell;
  const int panel_w = 120;
  std::vector<LegendRow> rows = legendRows();
  rows.resize(3);  // visible, occluded, occupied
  const int map_w = g.width * k;
  const int map_h = g.height * k;
  cv::Mat img(std::max(map_h, 3 * kLegendRowPx + 2 * kPanelPad), map_w + panel_w, CV_8UC3,
              bgr(palette::kBackground));
  cv::Mat occluded(img.rows, img.cols, CV_8UC1, cv::Scalar(0));
  // Pixel by pixel through row pointers: a ROI setTo per cell (250k cells, two each) cost ~40 ms,
  // most of a whole `srq visibility` run.
  for (int py = 0; py < map_h; ++py) {
    const int y = g.height - 1 - py / k;  // image rows run from the largest y down
    auto* out = img.ptr<cv::Vec3b>(py);
    auto* mask = occluded.ptr<std::uint8_t>(py);
    for (int px = 0; px < map_w; ++px) {
      const CellState s = visibility.at(CellIndex(px / k, y));
      out[px] = bgrVec(stateColour(s));
      mask[px] = hiddenCell(s) ? 255 : 0;
    }
  }
  hatch(img, cv::Rect(0, 0, map_w, map_h), occluded);
  layoutLegend(rows, map_w + kPanelPad, kPanelPad, panel_w - 2 * kPanelPad);
  drawLegend(img, rows);
  return toRgbImage(img);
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
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw IoError(path + ": cannot write an empty or inconsistent image as PNG");
  }
  // libpng directly, not cv::imwrite (codecs plugin): the heatmap PNG was srq process's largest
  // single cost (mapping/png_write.hpp); same pixels.
  mapping::writePng8(path, image.rgb.data(), image.width, image.height, 3);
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
  std::vector<float> rows(grid.values.size());
  for (int y = 0; y < g.height; ++y) {
    const float* src = grid.values.data() + static_cast<std::size_t>(y) * g.width;
    std::copy(src, src + g.width,
              rows.data() + static_cast<std::size_t>(g.height - 1 - y) * g.width);  // +y up
  }
  // Not cv::imwrite: the same file (tiff_write.hpp) without loading the codecs plugin.
  mapping::writeFloatTiff32(path, rows.data(), g.width, g.height);
}

struct HeatmapVideo::Impl {
  std::unique_ptr<mapping::codecs::VideoWriter> writer;
  cv::Size size;
  bool closed = false;
};

HeatmapVideo::HeatmapVideo(std::string path, double fps_hz)
    : path_(std::move(path)), fps_hz_(fps_hz), impl_(std::make_unique<Impl>()) {
  if (!std::isfinite(fps_hz) || fps_hz <= 0.0) {
    throw InvalidArgument(path_ + ": video frame rate must be finite and > 0");
  }
  // The writer lives in the codecs plugin: a missing plugin stops the run here, before any
  // frame, not as a failure of every frame.
  try {
    (void)mapping::codecs::pluginPath();
  } catch (const IoError& e) {
    throw IoError(path_ + ": cannot write video (" + e.what() + ")");
  }
}

HeatmapVideo::~HeatmapVideo() = default;

void HeatmapVideo::write(const RgbImage& image) {
  if (impl_->closed) {
    throw IoError(path_ + ": video already closed");
  }
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw IoError(path_ + ": cannot add an empty or inconsistent image to the video");
  }
  // cv::Mat has no constructor over const data; rgb is only read (cvtColor's source).
  cv::Mat rgb(image.height, image.width, CV_8UC3,
              const_cast<std::uint8_t*>(image.rgb.data()));  // NOLINT(*-const-cast)
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!impl_->writer) {
    impl_->size = bgr.size();
    impl_->writer =
        std::make_unique<mapping::codecs::VideoWriter>(path_, fps_hz_, bgr.cols, bgr.rows);
  }
  if (bgr.size() != impl_->size) {
    cv::Mat scaled;
    cv::resize(bgr, scaled, impl_->size, 0, 0, cv::INTER_AREA);
    bgr = scaled;
  }
  impl_->writer->write(bgr);
  ++frames_;
}

void HeatmapVideo::close() {
  if (impl_->writer) {
    impl_->writer->close();
  }
  impl_->closed = true;
}

}  // namespace srq::services

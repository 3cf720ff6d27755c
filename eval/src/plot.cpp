// Line plots with OpenCV (kept in this one file: OpenCV headers are heavy).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/eval/report.hpp"
#include "srq/mapping/codecs.hpp"
#include "srq/mapping/opencv_logging.hpp"
#include "srq/services/palette.hpp"

namespace srq::eval {
namespace {

[[maybe_unused]] const bool kOpenCvQuietAtStart = mapping::quietOpenCvLogging();

cv::Scalar colour(int bgr) {
  return {static_cast<double>(bgr >> 16 & 0xff), static_cast<double>(bgr >> 8 & 0xff),
          static_cast<double>(bgr & 0xff)};
}
cv::Scalar colour(services::Rgb c) {
  return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
}

// A "nice" tick step for a range.
double niceStep(double range) {
  const double raw = range / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) {
      return m * mag;
    }
  }
  return 10.0 * mag;
}

// The canvas [px]: width, height, and the margins of the axes' box (left, right, top, bottom).
constexpr int W = 900;
constexpr int H = 560;
constexpr int L = 80;
constexpr int R = 170;
constexpr int T = 50;
constexpr int B = 60;

/// The data range the plot shows, with the data-to-pixel maps.
struct PlotFrame {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;

  double px(double x) const { return L + (x - x0) / (x1 - x0) * (W - L - R); }
  double py(double y) const { return H - B - (y - y0) / (y1 - y0) * (H - T - B); }
};

/// The range of the curves and guides; an empty x range becomes [0, 1], an empty y range
/// +-1 around its value, and y gets 5 % margin.
PlotFrame plotFrame(const std::vector<PlotCurve>& curves, const std::vector<double>& guides_y) {
  PlotFrame f;
  for (const PlotCurve& c : curves) {
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      f.x0 = std::min(f.x0, c.x[i]);
      f.x1 = std::max(f.x1, c.x[i]);
      f.y0 = std::min(f.y0, c.y[i]);
      f.y1 = std::max(f.y1, c.y[i]);
    }
  }
  for (double g : guides_y) {
    f.y0 = std::min(f.y0, g);
    f.y1 = std::max(f.y1, g);
  }
  if (!(f.x0 < f.x1)) {
    f.x0 = 0.0;
    f.x1 = 1.0;
  }
  if (!(f.y0 < f.y1)) {
    f.y0 -= 1.0;
    f.y1 += 1.0;
  }
  const double pad = 0.05 * (f.y1 - f.y0);
  f.y0 -= pad;
  f.y1 += pad;
  return f;
}

/// Grid lines with their tick labels, the axes' box and the horizontal guides.
void drawAxes(cv::Mat& img, const PlotFrame& f, const std::vector<double>& guides_y) {
  namespace palette = services::palette;  // the colours of every srq picture
  const cv::Scalar black = colour(palette::kText);
  const cv::Scalar grey = colour(palette::kGrid);
  // Grid and ticks.
  const double xs = niceStep(f.x1 - f.x0);
  const double ys = niceStep(f.y1 - f.y0);
  for (double x = std::ceil(f.x0 / xs) * xs; x <= f.x1 + 1e-9; x += xs) {
    cv::line(img, {static_cast<int>(f.px(x)), T}, {static_cast<int>(f.px(x)), H - B}, grey, 1);
    cv::putText(img, formatted("%g", x), {static_cast<int>(f.px(x)) - 12, H - B + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(f.y0 / ys) * ys; y <= f.y1 + 1e-9; y += ys) {
    cv::line(img, {L, static_cast<int>(f.py(y))}, {W - R, static_cast<int>(f.py(y))}, grey, 1);
    cv::putText(img, formatted("%g", std::abs(y) < 1e-12 ? 0.0 : y),
                {L - 45, static_cast<int>(f.py(y)) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, {L, T}, {W - R, H - B}, black, 1);
  for (double g : guides_y) {
    cv::line(img, {L, static_cast<int>(f.py(g))}, {W - R, static_cast<int>(f.py(g))},
             colour(palette::kGuide), 2, cv::LINE_AA);
  }
}

/// Every curve (line and/or markers) with its legend entry right of the axes.
void drawCurves(cv::Mat& img, const PlotFrame& f, const std::vector<PlotCurve>& curves) {
  const cv::Scalar black = colour(services::palette::kText);
  int legend_y = T + 10;
  for (const PlotCurve& c : curves) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      pts.emplace_back(static_cast<int>(std::lround(f.px(c.x[i]))),
                       static_cast<int>(std::lround(f.py(c.y[i]))));
    }
    if (c.line && pts.size() >= 2) {
      cv::polylines(img, pts, false, colour(c.bgr), 2, cv::LINE_AA);
    }
    if (c.markers) {
      for (const cv::Point& q : pts) {
        cv::circle(img, q, 5, colour(c.bgr), cv::FILLED, cv::LINE_AA);
      }
    }
    cv::line(img, {W - R + 10, legend_y}, {W - R + 35, legend_y}, colour(c.bgr), 3);
    cv::putText(img, c.label, {W - R + 40, legend_y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
    legend_y += 22;
  }
}

/// Writes `img` as PNG.
/// @throws IoError when the file cannot be written
void writePng(const std::string& file, const cv::Mat& img) {
  bool ok = false;
  try {
    mapping::quietOpenCvLogging();
    ok = mapping::codecs::imwrite(file, img);
  } catch (const cv::Exception& e) {
    throw IoError(file + ": cannot write PNG (" + e.what() + ")");
  }
  if (!ok) {
    throw IoError(file + ": cannot write PNG");
  }
}
}  // namespace

void writeLinePlot(const std::string& file, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::vector<PlotCurve>& curves,
                   const std::vector<double>& guides_y) {
  cv::Mat img(H, W, CV_8UC3, colour(services::palette::kBackground));
  const PlotFrame f = plotFrame(curves, guides_y);
  drawAxes(img, f, guides_y);
  drawCurves(img, f, curves);
  const cv::Scalar black = colour(services::palette::kText);
  // Title on its own line at the top; the y-axis label on the line below it, above the axis: the
  // two never share a row, whatever their lengths.
  cv::putText(img, title, {L, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, x_label, {(W - R + L) / 2 - 40, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(img, y_label, {8, T - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  writePng(file, img);
}

}  // namespace srq::eval

// Line plots with OpenCV (kept in this one file: OpenCV headers are heavy).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "srq/base/errors.hpp"
#include "srq/eval/report.hpp"
#include "srq/mapping/codecs.hpp"
#include "srq/mapping/opencv_logging.hpp"
#include "srq/services/palette.hpp"

namespace srq::eval {
namespace {

[[maybe_unused]] const bool kOpenCvQuietAtStart = mapping::quietOpenCvLogging();

cv::Scalar colour(int bgr) { return cv::Scalar(bgr >> 16 & 0xff, bgr >> 8 & 0xff, bgr & 0xff); }
cv::Scalar colour(services::Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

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
}  // namespace

void writeLinePlot(const std::string& file, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::vector<PlotCurve>& curves,
                   const std::vector<double>& guides_y) {
  const int W = 900, H = 560, L = 80, R = 170, T = 50, B = 60;
  cv::Mat img(H, W, CV_8UC3, colour(services::palette::kBackground));
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotCurve& c : curves) {
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      x0 = std::min(x0, c.x[i]);
      x1 = std::max(x1, c.x[i]);
      y0 = std::min(y0, c.y[i]);
      y1 = std::max(y1, c.y[i]);
    }
  }
  for (double g : guides_y) {
    y0 = std::min(y0, g);
    y1 = std::max(y1, g);
  }
  if (!(x0 < x1)) {
    x0 = 0.0;
    x1 = 1.0;
  }
  if (!(y0 < y1)) {
    y0 -= 1.0;
    y1 += 1.0;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
  auto py = [&](double y) { return H - B - (y - y0) / (y1 - y0) * (H - T - B); };
  namespace palette = services::palette;  // the colours of every srq picture
  const cv::Scalar black = colour(palette::kText), grey = colour(palette::kGrid);
  // Grid and ticks.
  const double xs = niceStep(x1 - x0), ys = niceStep(y1 - y0);
  char buf[32];
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    cv::line(img, {static_cast<int>(px(x)), T}, {static_cast<int>(px(x)), H - B}, grey, 1);
    std::snprintf(buf, sizeof(buf), "%g", x);
    cv::putText(img, buf, {static_cast<int>(px(x)) - 12, H - B + 20}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9; y += ys) {
    cv::line(img, {L, static_cast<int>(py(y))}, {W - R, static_cast<int>(py(y))}, grey, 1);
    std::snprintf(buf, sizeof(buf), "%g", std::abs(y) < 1e-12 ? 0.0 : y);
    cv::putText(img, buf, {L - 45, static_cast<int>(py(y)) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {L, T}, {W - R, H - B}, black, 1);
  for (double g : guides_y) {
    cv::line(img, {L, static_cast<int>(py(g))}, {W - R, static_cast<int>(py(g))},
             colour(palette::kGuide), 2, cv::LINE_AA);
  }
  int legend_y = T + 10;
  for (const PlotCurve& c : curves) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      pts.emplace_back(static_cast<int>(std::lround(px(c.x[i]))),
                       static_cast<int>(std::lround(py(c.y[i]))));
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
  // Title on its own line at the top; the y-axis label on the line below it, above the axis: the
  // two never share a row, whatever their lengths.
  cv::putText(img, title, {L, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, x_label, {(W - R + L) / 2 - 40, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(img, y_label, {8, T - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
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

}  // namespace srq::eval

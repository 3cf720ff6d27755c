// writeLinePlot: the title and the y-axis label never share a pixel row (they used to overlap on
// the a-s plots), and the curves use the palette's series colours.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>

#include "srq/base/errors.hpp"
#include "srq/eval/report.hpp"
#include "srq/services/palette.hpp"

namespace srq::eval {
namespace {

namespace fs = std::filesystem;

// The plot's frame (writeLinePlot's fixed layout): the axes start at x = 80 and y = 50.
constexpr int kLeft = 80;
constexpr int kTop = 50;

std::set<int> inkRows(const cv::Mat& img, int x0, int x1, int y1) {
  std::set<int> rows;
  for (int y = 0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[0] < 128 && p[1] < 128 && p[2] < 128) {
        rows.insert(y);
      }
    }
  }
  return rows;
}

TEST(LinePlot, TitleAndAxisLabelDoNotOverlap) {
  const fs::path file =
      fs::temp_directory_path() / ("srq_plot_" + std::to_string(std::random_device{}()) + ".png");
  const services::Rgb blue = services::palette::kSeries[0];
  const PlotCurve c{
      "proposed", {0.0, 10.0, 20.0, 30.0}, {0.0, -2.0, 1.0, 0.5}, services::palette::bgrHex(blue)};
  writeLinePlot(file.string(), "s4_occluded_merge, run 0: a-s", "s [m]", "a [m/s^2]", {c},
                {4.0, -4.0});
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  fs::remove(file);
  ASSERT_FALSE(img.empty());
  const std::set<int> label = inkRows(img, 0, kLeft, kTop);
  const std::set<int> title = inkRows(img, kLeft + 100, img.cols - 200, kTop);
  ASSERT_FALSE(label.empty()) << "y-axis label drawn above the axis";
  ASSERT_FALSE(title.empty()) << "title drawn";
  EXPECT_LT(*title.rbegin(), *label.begin()) << "the title is above the y-axis label";
  // The curve is drawn in the palette's first series colour.
  int curve = 0;
  for (int y = kTop; y < img.rows; ++y) {
    for (int x = kLeft; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      curve += (p[2] == blue.r && p[1] == blue.g && p[0] == blue.b) ? 1 : 0;
    }
  }
  EXPECT_GT(curve, 100);
  EXPECT_THROW(writeLinePlot("/nonexistent/srq/p.png", "t", "x", "y", {c}, {}), IoError);
}

}  // namespace
}  // namespace srq::eval

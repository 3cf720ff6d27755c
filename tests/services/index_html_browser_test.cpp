// The page `srq process` writes (index.html), opened in a real headless browser (Debian's
// chromium): the screenshot has the requested size, is not blank, and shows the heatmap (its
// occluded grey, the ego's blue, the risk overlay's red). Skipped, with a message saying why, when
// /usr/bin/chromium is not installed. The browser only reads local files (file://) and runs with
// a fresh profile and every background network feature off.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "services/test_utils.hpp"
#include "srq/services/palette.hpp"

namespace srq::services {
namespace {

namespace fs = std::filesystem;

constexpr const char* kChromium = "/usr/bin/chromium";
constexpr int kWidth = 1280;
constexpr int kHeight = 1100;

/// Pixels within tol (every channel) of c.
int countNear(const cv::Mat& bgr, Rgb c, int tol) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += (std::abs(p[2] - c.r) <= tol && std::abs(p[1] - c.g) <= tol &&
            std::abs(p[0] - c.b) <= tol)
               ? 1
               : 0;
    }
  }
  return n;
}

TEST(IndexHtmlBrowser, HeadlessChromiumShowsTheHeatmap) {
  if (!fs::exists(kChromium)) {
    GTEST_SKIP() << kChromium << " not found: install Debian's chromium (scripts/setup does) to "
                 << "check index.html in a headless browser";
  }
  const test::TempDir dir("index_html");
  const fs::path out = dir.path() / "process";
  const std::string process = std::string(SRQ_BINARY) +
                              " process --recording " SRQ_DATA_DIR "/samples/av2_7fab2350 --out " +
                              out.string() + " --quiet > " + dir.file("process.log") + " 2>&1";
  ASSERT_EQ(std::system(process.c_str()), 0) << test::readText(dir.file("process.log"));
  ASSERT_TRUE(fs::exists(out / "index.html"));

  const fs::path profile = dir.path() / "chromium-profile";  // fresh, removed with dir
  fs::create_directories(profile);
  const std::string shot = dir.file("index.png");
  const std::string browse =
      std::string("timeout 120 ") + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --user-data-dir=" +
      profile.string() + " --screenshot=" + shot + " --window-size=" + std::to_string(kWidth) +
      "," + std::to_string(kHeight) + " file://" + (out / "index.html").string() + " > " +
      dir.file("chromium.log") + " 2>&1";
  ASSERT_EQ(std::system(browse.c_str()), 0) << test::readText(dir.file("chromium.log"));
  ASSERT_TRUE(fs::exists(shot)) << test::readText(dir.file("chromium.log"));

  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot << " is not a PNG";
  EXPECT_EQ(img.cols, kWidth);
  EXPECT_EQ(img.rows, kHeight);
  // Not blank: the page has structure (a uniform page has a standard deviation of 0).
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 60.0);
  // The first heatmap is on screen: a large occluded area, the ego box, the risk overlay. The
  // browser scales the image (max-width: 100%), so colours are matched with a tolerance.
  const int pixels = img.cols * img.rows;
  EXPECT_GT(countNear(img, palette::kOccluded, 10), pixels / 10) << "occluded raster";
  EXPECT_GT(countNear(img, palette::kEgo, 12), 60) << "ego";
  EXPECT_GT(countNear(img, palette::kRoute, 12), 300) << "route";
  int red = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      red += (p[2] > 150 && p[1] < 110 && p[0] < 110) ? 1 : 0;
    }
  }
  EXPECT_GT(red, 500) << "risk overlay";
}

}  // namespace
}  // namespace srq::services

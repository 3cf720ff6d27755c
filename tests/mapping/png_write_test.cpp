// writePng8 (libpng) decodes, with OpenCV's PNG reader, to exactly the pixels written;
// writeFloatTiff32 writes the very file cv::imwrite (libtiff) writes for a CV_32FC1 image.
#include "srq/mapping/png_write.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/mapping/tiff_write.hpp"

namespace srq::mapping {
namespace {

namespace fs = std::filesystem;

fs::path tmpFile(const std::string& name) {
  return fs::temp_directory_path() / ("srq_png_write_" + std::to_string(::getpid()) + "_" + name);
}

/// Pixels: flat areas, gradients and noise (what the filter and deflate must all get right).
std::vector<std::uint8_t> testPixels(int w, int h, int channels) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * channels);
  std::mt19937 rng(7);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < channels; ++c) {
        std::uint8_t v = 0;
        if (y < h / 3) {
          v = static_cast<std::uint8_t>(40 * c + 17);  // flat
        } else if (y < 2 * h / 3) {
          v = static_cast<std::uint8_t>(x * 3 + y + c * 50);  // gradient, wraps
        } else {
          v = static_cast<std::uint8_t>(rng());  // noise
        }
        px[(static_cast<std::size_t>(y) * w + x) * channels + c] = v;
      }
    }
  }
  return px;
}

void expectRoundTrip(int w, int h, int channels, int level) {
  SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(channels) +
               " level " + std::to_string(level));
  const std::vector<std::uint8_t> px = testPixels(w, h, channels);
  const fs::path file = tmpFile("rt.png");
  writePng8(file.string(), px.data(), w, h, channels, level);
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  fs::remove(file);
  ASSERT_FALSE(img.empty());
  ASSERT_EQ(img.cols, w);
  ASSERT_EQ(img.rows, h);
  ASSERT_EQ(img.channels(), channels);
  ASSERT_EQ(img.depth(), CV_8U);
  std::size_t mismatches = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < channels; ++c) {
        // OpenCV hands colour back as BGR(A): channel c of ours is its channel 2 - c.
        const int cv_c = channels >= 3 && c < 3 ? 2 - c : c;
        const std::uint8_t want = px[(static_cast<std::size_t>(y) * w + x) * channels + c];
        if (img.ptr<std::uint8_t>(y)[x * channels + cv_c] != want) {
          ++mismatches;
        }
      }
    }
  }
  EXPECT_EQ(mismatches, 0U);
}

TEST(PngWrite, DecodesToTheSamePixels) {
  expectRoundTrip(1200, 1028, 3, 1);  // the heatmap's size
  expectRoundTrip(37, 5, 3, 9);
  expectRoundTrip(64, 48, 1, 1);
  expectRoundTrip(17, 9, 4, 6);
  expectRoundTrip(1, 1, 3, 1);
}

TEST(PngWrite, BadInputAndUnwritablePathsAreErrors) {
  const std::vector<std::uint8_t> px(12, 0);
  EXPECT_THROW(writePng8(tmpFile("a.png").string(), px.data(), 0, 4, 3), InvalidArgument);
  EXPECT_THROW(writePng8(tmpFile("a.png").string(), px.data(), 2, 2, 2), InvalidArgument);
  EXPECT_THROW(writePng8(tmpFile("a.png").string(), px.data(), 2, 2, 3, 0), InvalidArgument);
  EXPECT_THROW(writePng8(tmpFile("a.png").string(), px.data(), 2, 2, 3, 10), InvalidArgument);
  try {
    writePng8("/nonexistent_dir/x.png", px.data(), 2, 2, 3);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/x.png: cannot write PNG"),
              std::string::npos)
        << e.what();
  }
}

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Sizes: the risk raster's (500 x 500: 4-row strips, SHORT byte counts), a tiny one (one strip,
// inline arrays), one whose rows exceed 8 KiB (one row per strip) and one of 16 strips
// (16 strips: SHORT offsets and counts, out of line).
TEST(TiffWrite, SameFileAsOpenCvAndSameValues) {
  for (const auto& [w, h] : {std::pair{500, 500}, std::pair{7, 3}, std::pair{3000, 5},
                             std::pair{64, 512}, std::pair{1, 1}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    cv::Mat m(h, w, CV_32FC1);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1e3F, 1e3F);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        m.at<float>(y, x) = (x + y) % 5 == 0 ? 0.0F : u(rng);
      }
    }
    const fs::path ours = tmpFile("ours.tiff");
    const fs::path theirs = tmpFile("theirs.tiff");
    writeFloatTiff32(ours.string(), m.ptr<float>(0), w, h);
    ASSERT_TRUE(cv::imwrite(theirs.string(), m));
    EXPECT_EQ(readBytes(ours), readBytes(theirs));
    const cv::Mat back = cv::imread(ours.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), CV_32FC1);
    EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
    fs::remove(ours);
    fs::remove(theirs);
  }
  const float v = 1.0F;
  EXPECT_THROW(writeFloatTiff32(tmpFile("x.tiff").string(), &v, 0, 1), InvalidArgument);
  try {
    writeFloatTiff32("/nonexistent_dir/x.tiff", &v, 1, 1);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent_dir/x.tiff: cannot write TIFF (", 0), 0U)
        << e.what();
  }
}

// A device that refuses every write (/dev/full: "no space left"): libpng's and libtiff's own
// write errors come back as IoError naming the file, not as a crash or a truncated file reported
// written.
TEST(ImageWrite, WriteFailuresAreIoErrors) {
  if (!fs::exists("/dev/full")) {
    GTEST_SKIP() << "no /dev/full";
  }
  const std::vector<std::uint8_t> px = testPixels(1200, 1028, 3);
  try {
    writePng8("/dev/full", px.data(), 1200, 1028, 3);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/dev/full: cannot write PNG", 0), 0U) << e.what();
  }
  const std::vector<float> risk(std::size_t{500} * 500, 0.5F);
  try {
    writeFloatTiff32("/dev/full", risk.data(), 500, 500);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/dev/full: cannot write TIFF", 0), 0U) << e.what();
  }
}

}  // namespace
}  // namespace srq::mapping

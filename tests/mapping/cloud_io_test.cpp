// Cloud readers: KITTI .bin (4 and 5 floats), PCD (ascii, binary), and bad files with their
// documented error types. Bad files are written to a temp dir by the tests themselves.
#include "srq/mapping/cloud_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "mapping/test_utils.hpp"
#include "srq/risk/errors.hpp"

namespace srq::mapping {
namespace {

std::string floats(const std::vector<float>& v) {
  std::string s(v.size() * sizeof(float), '\0');
  std::memcpy(s.data(), v.data(), s.size());
  return s;
}

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(CloudIo, KittiBinDropsAndCountsNonFinitePoints) {
  const auto dir = test::tempDir("kitti_ok");
  const auto path = dir / "a.bin";
  test::writeBytes(path, floats({1, 2, 3, 0.5F, kNaN, 0, 0, 1, 4, kInf, 6, 1, 7, 8, 9, 0.25F}));
  CloudReadStats stats;
  const PointCloud c = readCloud(path.string(), CloudFormat::kKitti, &stats);
  EXPECT_EQ(stats.points_read, 4U);
  EXPECT_EQ(stats.points_dropped_nonfinite, 2U);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[0], Point3f(1, 2, 3));
  EXPECT_EQ(c.xyz[1], Point3f(7, 8, 9));
  ASSERT_TRUE(c.hasIntensity());
  EXPECT_FLOAT_EQ(c.intensity[0], 0.5F);
  EXPECT_FLOAT_EQ(c.intensity[1], 0.25F);
}

TEST(CloudIo, Kitti5IgnoresTheFifthFloat) {
  const auto dir = test::tempDir("kitti5");
  const auto path = dir / "a.bin";
  test::writeBytes(path, floats({1, 2, 3, 10, 31, 4, 5, 6, 20, 7}));
  const PointCloud c = readCloud(path.string(), CloudFormat::kKitti5);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[1], Point3f(4, 5, 6));
  EXPECT_FLOAT_EQ(c.intensity[1], 20.0F);
  // The same 40 bytes are not a whole number of 16-byte KITTI records.
  EXPECT_THROW(readCloud(path.string(), CloudFormat::kKitti), ParseError);
}

TEST(CloudIo, SizeNotAMultipleOfTheRecordIsAParseErrorNamingTheFile) {
  const auto dir = test::tempDir("kitti_bad_size");
  const auto path = dir / "truncated.bin";
  test::writeBytes(path, floats({1, 2, 3, 4, 5}));  // 20 bytes
  try {
    readCloud(path.string(), CloudFormat::kKitti);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("16-byte"), std::string::npos) << e.what();
  }
}

TEST(CloudIo, NoFinitePointIsAValidationError) {
  const auto dir = test::tempDir("kitti_nan");
  const auto all_nan = dir / "nan.bin";
  test::writeBytes(all_nan, floats({kNaN, 0, 0, 0, 0, kInf, 0, 0}));
  try {
    readCloud(all_nan.string(), CloudFormat::kKitti);
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("nan.bin"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no finite point"), std::string::npos);
  }
  const auto empty = dir / "empty.bin";
  test::writeBytes(empty, "");
  EXPECT_THROW(readCloud(empty.string(), CloudFormat::kKitti), ValidationError);
}

TEST(CloudIo, MissingFileIsAnIoError) {
  EXPECT_THROW(readCloud("/nonexistent/srq/x.bin", CloudFormat::kKitti), IoError);
  EXPECT_THROW(readCloud("/nonexistent/srq/x.pcd", CloudFormat::kPcd), IoError);
}

TEST(CloudIo, AsciiPcdWithIntensityAndNaN) {
  const auto dir = test::tempDir("pcd_ascii");
  const auto path = dir / "a.pcd";
  test::writeBytes(path,
                   "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z "
                   "intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3 9\nnan nan nan 0\n"
                   "4.5 -5 6 7\n");
  CloudReadStats stats;
  const PointCloud c = readCloud(path.string(), CloudFormat::kPcd, &stats);
  EXPECT_EQ(stats.points_read, 3U);
  EXPECT_EQ(stats.points_dropped_nonfinite, 1U);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[1], Point3f(4.5F, -5, 6));
  ASSERT_TRUE(c.hasIntensity());
  EXPECT_FLOAT_EQ(c.intensity[0], 9.0F);
}

TEST(CloudIo, BinaryPcdWithoutIntensityAndDoubleFields) {
  const auto dir = test::tempDir("pcd_binary");
  const auto path = dir / "b.pcd";
  std::string bytes =
      "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  const double v[6] = {1.5, 2.5, -3.5, 10, 20, 30};
  bytes.append(reinterpret_cast<const char*>(v), sizeof(v));
  test::writeBytes(path, bytes);
  const PointCloud c = readCloud(path.string(), CloudFormat::kPcd);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[0], Point3f(1.5F, 2.5F, -3.5F));
  EXPECT_EQ(c.xyz[1], Point3f(10, 20, 30));
  EXPECT_FALSE(c.hasIntensity());
}

TEST(CloudIo, NotAPcdIsAParseErrorNamingTheFile) {
  const auto dir = test::tempDir("pcd_bad");
  const auto path = dir / "garbage.pcd";
  test::writeBytes(path, "this is not a point cloud\n\x01\x02\x03");
  try {
    readCloud(path.string(), CloudFormat::kPcd);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.pcd"), std::string::npos) << e.what();
  }
  // A PCD whose fields lack x/y/z.
  const auto no_xyz = dir / "no_xyz.pcd";
  test::writeBytes(no_xyz,
                   "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\n"
                   "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n");
  EXPECT_THROW(readCloud(no_xyz.string(), CloudFormat::kPcd), ParseError);
}

// Runs readCloud on a PCD file with this text; expects a ParseError naming the file and `what`.
void expectPcdParseError(const std::string& name, const std::string& text,
                         const std::string& what) {
  const auto dir = test::tempDir("pcd_fuzz");
  const auto path = dir / name;
  test::writeBytes(path, text);
  try {
    readCloud(path.string(), CloudFormat::kPcd);
    ADD_FAILURE() << name << ": expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

// Found with tests/fuzz (fuzz_cloud_pcd): a field declared TYPE F, SIZE 2 (no such PCL type) was
// read as a 4-byte float, past the end of the last point (heap-buffer-overflow).
TEST(CloudIo, PcdFieldOfUnknownTypeIsAParseError) {
  std::string bytes =
      "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 2\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n";
  bytes.append(14, '\0');
  expectPcdParseError("f16.pcd", bytes, "intensity");
}

// Signed overflow in the header check (UBSan): SIZE x COUNT and WIDTH x HEIGHT of huge counts.
TEST(CloudIo, PcdHeaderWithHugeCountsIsAParseError) {
  expectPcdParseError("size.pcd",
                      "VERSION .7\nFIELDS x y z\nSIZE 9223372036854775807 4 4\nTYPE F F F\n"
                      "COUNT 2 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n",
                      "is not a count");
  expectPcdParseError("size3.pcd",
                      "VERSION .7\nFIELDS x y z\nSIZE 3 4 4\nTYPE F F F\n"
                      "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "SIZE '3'");
  expectPcdParseError("width.pcd",
                      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                      "WIDTH 9223372036854775807\nHEIGHT 2\nPOINTS 1\nDATA binary\n",
                      "is not a count");
  // The largest counts PCL can hold: WIDTH x HEIGHT fits, POINTS x 12 bytes needs a 50 GB file.
  expectPcdParseError("points.pcd",
                      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                      "WIDTH 4294967295\nHEIGHT 1\nPOINTS 4294967295\nDATA binary\n1234",
                      "binary data shorter");
}

// Found with tests/fuzz (fuzz_cloud_pcd): a binary_compressed body whose stored uncompressed size
// (0) is smaller than POINTS x point size made PCL unpack 64 points into an empty buffer (SEGV).
TEST(CloudIo, PcdCompressedSizesMustMatchTheHeader) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA binary_compressed\n";
  const auto sizes = [](std::uint32_t compressed, std::uint32_t uncompressed) {
    std::string s(8, '\0');
    std::memcpy(s.data(), &compressed, 4);
    std::memcpy(s.data() + 4, &uncompressed, 4);
    return s;
  };
  expectPcdParseError("zero.pcd", head + sizes(0, 0), "uncompressed size 0");
  expectPcdParseError("short.pcd", head + sizes(100, 24) + std::string(10, '\0'),
                      "shorter than its compressed size");
  expectPcdParseError("nosizes.pcd", head + "abc", "no size header");
  // A literal-only LZF stream of the 24 bytes is read back exactly.
  const float xyz[6] = {1, 3, 2, 4, -1, 5};  // field-major: x0 x1 y0 y1 z0 z1
  std::string lzf(1, static_cast<char>(23));
  lzf.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  const auto dir = test::tempDir("pcd_compressed");
  const auto path = dir / "ok.pcd";
  test::writeBytes(path, head + sizes(25, 24) + lzf);
  const PointCloud c = readCloud(path.string(), CloudFormat::kPcd);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[0], Point3f(1, 2, -1));
  EXPECT_EQ(c.xyz[1], Point3f(3, 4, 5));
}

// Found with tests/fuzz (fuzz_cloud_pcd): a garbled ASCII body (a line with one token, numbers
// with trailing garbage) crashed PCL's ASCII reader (SEGV); every point line is checked first.
TEST(CloudIo, PcdAsciiBodyIsCheckedLineByLine) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n";
  expectPcdParseError("tokens.pcd", head + "1 2 3\n4 5\n", "line 11 has 2 values, expected 3");
  expectPcdParseError("garbage.pcd", head + "1 2 3\nCOLUMNS\n", "'COLUMNS' is not a number");
  expectPcdParseError("short.pcd", head + "1 2 3\n", "1 of 2 points");
  // The stored crash input itself.
  const std::string crash =
      std::string(SRQ_SOURCE_DIR) + "/tests/fuzz/regressions/cloud_pcd_pcl_ascii_segv.pcd";
  EXPECT_THROW(readCloud(crash, CloudFormat::kPcd), ParseError);
  // Blank lines between points and COUNT > 1 are fine.
  const auto dir = test::tempDir("pcd_ascii_ok");
  const auto path = dir / "ok.pcd";
  test::writeBytes(path,
                   "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\n"
                   "HEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n\n4 5 6\n");
  const PointCloud c = readCloud(path.string(), CloudFormat::kPcd);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[1], Point3f(4, 5, 6));
}

TEST(CloudIo, KittiFrameFromTheDataFolder) {
  CloudReadStats stats;
  const PointCloud c =
      readCloud(test::dataDir() + "/kitti_raw/0000000000.bin", CloudFormat::kKitti, &stats);
  EXPECT_EQ(stats.points_read, 122626U);  // file size / 16
  EXPECT_EQ(c.size() + stats.points_dropped_nonfinite, stats.points_read);
  // HDL-64 reflectance is in [0, 1].
  EXPECT_GE(*std::min_element(c.intensity.begin(), c.intensity.end()), 0.0F);
  EXPECT_LE(*std::max_element(c.intensity.begin(), c.intensity.end()), 1.0F);
}

TEST(CloudIo, WriteThenReadRoundTrip) {
  const auto dir = test::tempDir("roundtrip");
  PointCloud c;
  c.xyz = {Point3f(1, 2, 3), Point3f(-4, 5.5F, 0)};
  c.intensity = {0.1F, 0.9F};
  writeKittiBin(c, (dir / "c.bin").string());
  const PointCloud r = readCloud((dir / "c.bin").string(), CloudFormat::kKitti);
  EXPECT_EQ(r.xyz, c.xyz);
  EXPECT_EQ(r.intensity, c.intensity);
}

TEST(CloudIo, FormatNames) {
  EXPECT_EQ(cloudFormatFromName("kitti5"), CloudFormat::kKitti5);
  EXPECT_EQ(cloudFormatFromName("pcd"), CloudFormat::kPcd);
  EXPECT_FALSE(cloudFormatFromName("las").has_value());
  EXPECT_EQ(cloudFormatName(CloudFormat::kKitti), "kitti");
}

}  // namespace
}  // namespace srq::mapping

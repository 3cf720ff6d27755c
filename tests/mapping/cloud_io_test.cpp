// Cloud readers: KITTI .bin (4 and 5 floats), PCD (ascii, binary), and bad files with their
// documented error types. Bad files are written to a temp dir by the tests themselves.
#include "srq/mapping/cloud_io.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "mapping/test_utils.hpp"
#include "srq/base/errors.hpp"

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
  const std::array<double, 6> v = {1.5, 2.5, -3.5, 10, 20, 30};
  bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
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
  const std::array<float, 6> xyz = {1, 3, 2, 4, -1, 5};  // field-major: x0 x1 y0 y1 z0 z1
  std::string lzf(1, static_cast<char>(23));
  lzf.append(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(float));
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

// Found with tests/fuzz (fuzz_cloud_pcd): PCL's reader parses header lines after DATA until one it
// does not know, so a binary body starting "COLUMNS..." re-declared the fields after srq's check
// and PCL read past its buffer (SEGV). Header keywords after DATA are rejected; empty, comment and
// VERSION lines (a binary body may start with '\n' or '#') are skipped as PCL does.
TEST(CloudIo, PcdHeaderKeywordAfterDataIsAParseError) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA binary\n";
  expectPcdParseError("columns.pcd", head + "COLUMNSd;o" + std::string(24, '\0'),
                      "the line after DATA starts with header keyword 'COLUMNS'");
  expectPcdParseError("points.pcd", head + "\n# c\nPOINTS 9" + std::string(24, '\0'),
                      "header keyword 'POINTS'");
  expectPcdParseError("data.pcd", head + "DATA ascii\n1 2 3\n4 5 6\n" + std::string(24, '\0'),
                      "header keyword 'DATA'");
  // The stored crash input itself.
  const std::string crash =
      std::string(SRQ_SOURCE_DIR) + "/tests/fuzz/regressions/cloud_pcd_pcl_binary_alloc.pcd";
  EXPECT_THROW(readCloud(crash, CloudFormat::kPcd), ParseError);
  try {
    readCloud(crash, CloudFormat::kPcd);
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("header keyword 'COLUMNS'"), std::string::npos)
        << e.what();
  }
  // A binary body whose first bytes are '\n' and '#' (x0 = 0x0a2300.. as little-endian bytes) is
  // a valid file: PCL skips those "lines" and reads the body from the byte after DATA.
  const std::array<float, 6> xyz = {1, 2, 3, 4, 5, 6};
  std::string body(reinterpret_cast<const char*>(xyz.data()), xyz.size() * sizeof(float));
  body[0] = '\n';
  body[1] = '#';
  const auto dir = test::tempDir("pcd_binary_ok");
  const auto path = dir / "ok.pcd";
  test::writeBytes(path, head + body);
  const PointCloud c = readCloud(path.string(), CloudFormat::kPcd);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[1], Point3f(4, 5, 6));
}

// Found with tests/fuzz (fuzz_cloud_pcd): a header starting with a line holding only "\r" (skipped
// by srq's check) ended PCL's header there, and PCL read the ASCII body with no fields (SEGV).
// Blank lines that are not empty, and vertical tabs / form feeds (where srq and PCL would split a
// line differently), are rejected in the header and in an ASCII body.
TEST(CloudIo, PcdLinesPclWouldReadDifferentlyAreParseErrors) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n";
  expectPcdParseError("cr.pcd", "\r\n" + head + "1 2 3\n4 5 6\n", "line 1 is blank but not empty");
  expectPcdParseError("tab.pcd", "VERSION 0.7\n \t\n" + head.substr(12) + "1 2 3\n4 5 6\n",
                      "line 2 is blank but not empty");
  expectPcdParseError("vt.pcd", head + "1 2 3\n4\v5 6\n", "line 11 holds a vertical tab");
  expectPcdParseError("ff.pcd", "VERSION 0.7\nFIELDS x\fy z\n" + head.substr(25) + "1 2 3\n",
                      "line 2 holds a vertical tab or form feed");
  expectPcdParseError("blank_point.pcd", head + "1 2 3\n  \n4 5 6\n", "line 11 is blank");
  const std::string crash =
      std::string(SRQ_SOURCE_DIR) + "/tests/fuzz/regressions/cloud_pcd_pcl_blank_header_line.pcd";
  EXPECT_THROW(readCloud(crash, CloudFormat::kPcd), ParseError);
  // CRLF line ends, comments and empty lines are fine.
  const auto dir = test::tempDir("pcd_crlf_ok");
  const auto path = dir / "ok.pcd";
  test::writeBytes(path,
                   "# .PCD v0.7\r\nVERSION 0.7\r\n\nFIELDS x y z\r\nSIZE 4 4 4\r\nTYPE F F F\r\n"
                   "COUNT 1 1 1\r\nWIDTH 2\r\nHEIGHT 1\r\nPOINTS 2\r\nDATA ascii\r\n1 2 3\r\n\n"
                   "4 5 6\r\n");
  const PointCloud c = readCloud(path.string(), CloudFormat::kPcd);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.xyz[1], Point3f(4, 5, 6));
}

// The header's field declarations are checked before PCL sees them: order, counts, types, sizes.
TEST(CloudIo, PcdFieldDeclarationsAreCheckedInTheHeader) {
  const std::string tail = "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" + std::string(12, '\0');
  expectPcdParseError("type_first.pcd",
                      "FIELDS x y z\nTYPE F F F\nSIZE 4 4 4\nCOUNT 1 1 1\n" + tail,
                      "TYPE before FIELDS, SIZE, TYPE in this order");
  expectPcdParseError("fields_twice.pcd",
                      "FIELDS x y z\nSIZE 4 4 4\nFIELDS x y\nTYPE F F F\nCOUNT 1 1 1\n" + tail,
                      "FIELDS given twice");
  expectPcdParseError("letter.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F Q F\nCOUNT 1 1 1\n" + tail,
                      "field 'y': TYPE 'Q' with SIZE 4 is not a PCD type");
  expectPcdParseError("count0.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 0\n" + tail,
                      "field 'z': COUNT 0");
  expectPcdParseError("nosize.pcd",
                      "FIELDS x y z\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "FIELDS, SIZE, TYPE, WIDTH and POINTS must come before DATA");
  expectPcdParseError("record.pcd",
                      "FIELDS x y z d\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 9000\n" + tail,
                      "point record (SIZE x COUNT over the fields) larger than 65536 bytes");
  // binary_compressed: a body of more than 1 GiB, or more than LZF can expand to, is rejected
  // before PCL allocates it.
  const auto compressed = [](std::uint32_t points, std::uint32_t packed, std::uint32_t unpacked) {
    std::string s = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                    std::to_string(points) + "\nHEIGHT 1\nPOINTS " + std::to_string(points) +
                    "\nDATA binary_compressed\n";
    s.append(reinterpret_cast<const char*>(&packed), 4);
    s.append(reinterpret_cast<const char*>(&unpacked), 4);
    s.append(packed, '\0');
    return s;
  };
  expectPcdParseError("gib.pcd", compressed(100000000, 16, 1200000000),
                      "POINTS x point size is more than 1073741824 bytes");
  expectPcdParseError("ratio.pcd", compressed(1000, 100, 12000),
                      "uncompressed size 12000 is more than 88 x the compressed size 100");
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

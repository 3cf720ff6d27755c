// Conversions between srq value types and DDS messages, and their boundary validation
// (services/include/srq/services/dds/convert.hpp).

#include "srq/services/dds/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

/// Runs f, expects a ValidationError whose message contains `field`.
template <typename F>
void expectRejected(F&& f, const std::string& field) {
  try {
    f();
    FAIL() << "expected ValidationError naming " << field;
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
        << "message '" << e.what() << "' does not name " << field;
  }
}

float floatAt(const std::vector<std::uint8_t>& data, std::size_t byte) {
  float v = 0.0F;
  std::memcpy(&v, data.data() + byte, 4);
  return v;
}

// ---- stamps -----------------------------------------------------------------------------------

TEST(DdsTime, SplitsSecondsAndNanoseconds) {
  const msg::Time t = toTime(1.5);
  EXPECT_EQ(t.sec, 1);
  EXPECT_EQ(t.nanosec, 500000000U);
  // Rounding up to a full second carries into sec instead of nanosec = 1e9.
  const msg::Time carry = toTime(2.9999999999);
  EXPECT_EQ(carry.sec, 3);
  EXPECT_EQ(carry.nanosec, 0U);
  EXPECT_DOUBLE_EQ(toSeconds(toTime(1234.25)), 1234.25);
  EXPECT_THROW(toTime(-1.0), InvalidArgument);
  EXPECT_THROW(toTime(std::nan("")), InvalidArgument);
}

TEST(DdsTime, ValidateStampRejectsNanosecondOverflow) {
  msg::Time t{5, 1000000000U};
  expectRejected([&] { validateStamp(t, "EgoState.header"); }, "EgoState.header.stamp.nanosec");
  t = msg::Time{-2, 0};
  expectRejected([&] { validateStamp(t, "Image.header"); }, "Image.header.stamp.sec");
}

// ---- risk image -------------------------------------------------------------------------------

// A 3 x 2 raster, value = 10 row + col. Row 0 is the smallest y; the image flips it:
//   image row 0:  10 11 12   (raster row 1, top)
//   image row 1:   0  1  2   (raster row 0)
FloatGrid smallRisk() {
  GridGeometry g;
  g.origin_m = {-1.0, 2.0};
  g.resolution_m = 0.5;
  g.width = 3;
  g.height = 2;
  FloatGrid f = FloatGrid::zeros(g);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) {
      f.at(CellIndex(c, r)) = static_cast<float>(10 * r + c);
    }
  }
  return f;
}

TEST(DdsRiskImage, GeometryEncodingAndFlippedRows) {
  ImageMessage img = toRiskImage(smallRisk(), {12.5, "map"});
  EXPECT_EQ(img.width, 3U);
  EXPECT_EQ(img.height, 2U);
  EXPECT_EQ(img.encoding, "32FC1");
  EXPECT_EQ(img.step, 12U);
  ASSERT_EQ(img.data.size(), 24U);
  EXPECT_FLOAT_EQ(floatAt(img.data, 0), 10.0F);  // image (0,0) = raster (0,1)
  EXPECT_FLOAT_EQ(floatAt(img.data, 8), 12.0F);  // image (2,0) = raster (2,1)
  EXPECT_FLOAT_EQ(floatAt(img.data, 12), 0.0F);  // image (0,1) = raster (0,0)
  const msg::Image& m = img.view();
  EXPECT_EQ(m.header.stamp.sec, 12);
  EXPECT_EQ(m.header.stamp.nanosec, 500000000U);
  EXPECT_STREQ(m.header.frame_id, "map");
  EXPECT_EQ(m.data._length, 24U);
  EXPECT_EQ(m.is_bigendian, 0);
}

TEST(DdsRiskImage, RoundTripIsExact) {
  const FloatGrid in = smallRisk();
  ImageMessage img = toRiskImage(in, {1.0, "map"});
  const FloatGrid out = fromRiskImage(img.view(), in.geometry);
  EXPECT_EQ(out.values, in.values);
}

TEST(DdsRiskImage, RejectsSizeMismatches) {
  const FloatGrid in = smallRisk();
  ImageMessage img = toRiskImage(in, {1.0, "map"});
  img.data.pop_back();
  expectRejected([&] { fromRiskImage(img.view(), in.geometry); }, "Image.data");
  img = toRiskImage(in, {1.0, "map"});
  img.step = 8;  // less than width 3 x 4 bytes
  expectRejected([&] { fromRiskImage(img.view(), in.geometry); }, "Image.step");
  img = toRiskImage(in, {1.0, "map"});
  img.encoding = "rgb8";
  img.step = 9;
  img.data.resize(18);
  expectRejected([&] { fromRiskImage(img.view(), in.geometry); }, "Image.encoding");
  img = toRiskImage(in, {1.0, "map"});
  GridGeometry other = in.geometry;
  other.width = 4;
  expectRejected([&] { fromRiskImage(img.view(), other); }, "Image.width/height");
  FloatGrid bad = in;
  bad.values.pop_back();
  EXPECT_THROW(toRiskImage(bad, {1.0, "map"}), InvalidArgument);
}

// Found with tests/fuzz (fuzz_dds_message): a 0-wide image has an empty data sequence whose
// buffer is null after deserialisation; rows were still copied from it (memcpy from null).
TEST(DdsRiskImage, EmptyImageOfAnEmptyGridIsEmpty) {
  GridGeometry g;
  g.resolution_m = 0.5;
  g.width = 0;
  g.height = 3;
  std::string encoding = "32FC1";  // the C message holds a char*, as ImageMessage's own string
  msg::Image m{};
  m.height = 3;
  m.width = 0;
  m.step = 0;
  m.encoding = encoding.data();
  m.data._buffer = nullptr;
  m.data._length = 0;
  const FloatGrid out = fromRiskImage(m, g);
  EXPECT_EQ(out.values.size(), 0U);
  EXPECT_EQ(out.geometry.height, 3);
}

TEST(DdsRgbImage, StepAndSizeCheck) {
  std::vector<std::uint8_t> rgb(std::size_t{4} * 3 * 3, 7);
  ImageMessage img = toRgbImage(4, 3, rgb, {0.0, "map"});
  EXPECT_EQ(img.encoding, "rgb8");
  EXPECT_EQ(img.step, 12U);
  EXPECT_NO_THROW(validateImage(img.view()));
  rgb.pop_back();
  EXPECT_THROW(toRgbImage(4, 3, rgb, {0.0, "map"}), InvalidArgument);
  img.encoding = "yuv422";
  expectRejected([&] { validateImage(img.view()); }, "Image.encoding");
}

// ---- occupancy grid ---------------------------------------------------------------------------

TEST(DdsOccupancyGrid, ValuesGeometryAndRoundTrip) {
  GridGeometry g;
  g.origin_m = {10.0, -5.0};
  g.resolution_m = 0.25;
  g.width = 3;
  g.height = 2;
  VisibilityGrid v = VisibilityGrid::filled(g, CellState::kOccluded);
  v.at(CellIndex(1, 0)) = CellState::kVisible;
  v.at(CellIndex(2, 1)) = CellState::kOccupied;
  OccupancyGridMessage m = toOccupancyGrid(v, {3.0, "map"});
  const msg::OccupancyGrid& c = m.view();
  EXPECT_EQ(c.info.width, 3U);
  EXPECT_EQ(c.info.height, 2U);
  EXPECT_FLOAT_EQ(c.info.resolution, 0.25F);
  EXPECT_DOUBLE_EQ(c.info.origin.position.x, 10.0);
  EXPECT_DOUBLE_EQ(c.info.origin.position.y, -5.0);
  EXPECT_DOUBLE_EQ(c.info.origin.orientation.w, 1.0);
  ASSERT_EQ(c.data._length, 6U);
  // Row-major, row 0 = smallest y, no flip.
  const std::vector<std::int8_t> expected{-1, 0, -1, -1, -1, 100};
  EXPECT_EQ(std::vector<std::int8_t>(c.data._buffer, c.data._buffer + 6), expected);
  const VisibilityGrid back = fromOccupancyGrid(c);
  EXPECT_EQ(back.cells, v.cells);
  EXPECT_DOUBLE_EQ(back.geometry.resolution_m, 0.25);
  EXPECT_EQ(back.geometry.origin_m, g.origin_m);
}

TEST(DdsOccupancyGrid, MapServerThresholds) {
  GridGeometry g;
  g.width = 5;
  g.height = 1;
  OccupancyGridMessage m = toOccupancyGrid(VisibilityGrid::filled(g, CellState::kVisible), {});
  m.data = {19, 20, 64, 65, -1};
  const VisibilityGrid v = fromOccupancyGrid(m.view());
  EXPECT_EQ(v.cells[0], CellState::kVisible);
  EXPECT_EQ(v.cells[1], CellState::kOccluded);
  EXPECT_EQ(v.cells[2], CellState::kOccluded);
  EXPECT_EQ(v.cells[3], CellState::kOccupied);
  EXPECT_EQ(v.cells[4], CellState::kOccluded);
}

TEST(DdsOccupancyGrid, RejectsBadFields) {
  GridGeometry g;
  g.width = 2;
  g.height = 2;
  const VisibilityGrid v = VisibilityGrid::filled(g, CellState::kVisible);
  OccupancyGridMessage m = toOccupancyGrid(v, {});
  m.data.push_back(0);
  expectRejected([&] { fromOccupancyGrid(m.view()); }, "OccupancyGrid.data");
  m = toOccupancyGrid(v, {});
  m.data[3] = 101;
  expectRejected([&] { fromOccupancyGrid(m.view()); }, "OccupancyGrid.data[3]");
  m = toOccupancyGrid(v, {});
  m.resolution_m = 0.0F;
  expectRejected([&] { fromOccupancyGrid(m.view()); }, "OccupancyGrid.info.resolution");
  m = toOccupancyGrid(v, {});
  m.origin_x_m = std::numeric_limits<double>::quiet_NaN();
  expectRejected([&] { fromOccupancyGrid(m.view()); }, "OccupancyGrid.info.origin.position");
  // A rotated origin: the view() sets identity, so patch the C struct copy.
  m = toOccupancyGrid(v, {});
  msg::OccupancyGrid rotated = m.view();
  rotated.info.origin.orientation = msg::Quaternion{0.0, 0.0, std::sin(0.25), std::cos(0.25)};
  expectRejected([&] { fromOccupancyGrid(rotated); }, "OccupancyGrid.info.origin.orientation");
}

// ---- point clouds -----------------------------------------------------------------------------

srq::PointCloud threePoints(bool with_intensity) {
  srq::PointCloud c;
  c.xyz = {{1.0F, 2.0F, 3.0F}, {-4.5F, 0.25F, 1e3F}, {0.0F, 0.0F, -1.0F}};
  if (with_intensity) {
    c.intensity = {0.1F, 0.2F, 0.3F};
  }
  return c;
}

TEST(DdsPointCloud2, RoundTripWithIntensity) {
  const srq::PointCloud in = threePoints(true);
  PointCloud2Message m = toPointCloud2(in, {7.25, "lidar"});
  EXPECT_EQ(m.point_step, 16U);
  EXPECT_EQ(m.row_step, 48U);
  EXPECT_EQ(m.height, 1U);
  EXPECT_EQ(m.width, 3U);
  ASSERT_EQ(m.fields.size(), 4U);
  EXPECT_EQ(m.fields[3].name, "intensity");
  const StampedCloud out = fromPointCloud2(m.view());
  EXPECT_DOUBLE_EQ(out.header.stamp_s, 7.25);
  EXPECT_EQ(out.header.frame_id, "lidar");
  ASSERT_EQ(out.cloud.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out.cloud.xyz[i], in.xyz[i]);
  }
  EXPECT_EQ(out.cloud.intensity, in.intensity);
  EXPECT_EQ(out.dropped_non_finite, 0U);
}

// A driver-style layout: 32-byte points with fields in another order, a uint16 "ring", and a
// padded organised cloud (2 rows x 2 points, row_step 72 > 2 x 32).
//   offset:  0 z | 4 pad | 8 x | 12 pad | 16 y | 20 intensity(uint16) | 22 ring | ... 32
TEST(DdsPointCloud2, FieldsFoundByNameWithPaddingAndRows) {
  PointCloud2Message m;
  m.header = {1.0, "velodyne"};
  m.fields = {{"z", 0, point_field::kFloat32, 1},
              {"x", 8, point_field::kFloat32, 1},
              {"y", 16, point_field::kFloat32, 1},
              {"intensity", 20, point_field::kUint16, 1},
              {"ring", 22, point_field::kUint16, 1}};
  m.point_step = 32;
  m.width = 2;
  m.height = 2;
  m.row_step = 72;
  m.data.assign(144, 0);
  auto put = [&](std::size_t row, std::size_t col, float x, float y, float z) {
    std::uint8_t* p = m.data.data() + row * 72 + col * 32;
    std::memcpy(p + 0, &z, 4);
    std::memcpy(p + 8, &x, 4);
    std::memcpy(p + 16, &y, 4);
  };
  put(0, 0, 1, 2, 3);
  put(0, 1, 4, 5, 6);
  put(1, 0, std::nanf(""), 0, 0);  // organised-cloud hole
  put(1, 1, 7, 8, 9);
  const StampedCloud out = fromPointCloud2(m.view());
  ASSERT_EQ(out.cloud.size(), 3U);
  EXPECT_EQ(out.dropped_non_finite, 1U);
  EXPECT_EQ(out.cloud.xyz[0], srq::Point3f(1, 2, 3));
  EXPECT_EQ(out.cloud.xyz[1], srq::Point3f(4, 5, 6));
  EXPECT_EQ(out.cloud.xyz[2], srq::Point3f(7, 8, 9));
  EXPECT_FALSE(out.cloud.hasIntensity());  // uint16 intensity is not read
}

// Found with tests/fuzz (fuzz_dds_message): width 0, row_step 0 and 4e9 rows pass the size
// checks (0 bytes expected, 0 given) and the row loop then spun for 4e9 empty rows (a hang).
TEST(DdsPointCloud2, ZeroWidthCloudWithBillionsOfRowsIsEmpty) {
  PointCloud2Message m = toPointCloud2(threePoints(false), {1.0, "lidar"});
  m.width = 0;
  m.height = 4000000000U;
  m.row_step = 0;
  m.data.clear();
  const StampedCloud out = fromPointCloud2(m.view());
  EXPECT_EQ(out.cloud.size(), 0U);
  EXPECT_EQ(out.dropped_non_finite, 0U);
}

TEST(DdsPointCloud2, RejectsInconsistentLayouts) {
  const srq::PointCloud in = threePoints(false);
  PointCloud2Message m = toPointCloud2(in, {1.0, "lidar"});
  m.fields.pop_back();  // no z
  expectRejected([&] { fromPointCloud2(m.view()); }, "no field named 'z'");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.fields[0].datatype = point_field::kFloat64;
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.fields[0] (x).datatype");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.fields[2].offset = 10;  // 10 + 4 > point_step 12
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.fields[2] (z).offset");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.row_step = 24;  // < 3 x 12
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.row_step");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.data.resize(35);
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.data");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.height = 2;  // data holds one row only
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.data");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.point_step = 0;
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.point_step");

  m = toPointCloud2(in, {1.0, "lidar"});
  m.is_bigendian = true;
  expectRejected([&] { fromPointCloud2(m.view()); }, "PointCloud2.is_bigendian");
}

// ---- ego state --------------------------------------------------------------------------------

TEST(DdsEgoState, RoundTripAndPlanarView) {
  StampedEgoState in;
  in.stamp_s = 100.125;
  in.pose_map = Eigen::Translation3d(3.0, -4.0, 0.5) *
                Eigen::AngleAxisd(M_PI / 6.0, Eigen::Vector3d::UnitZ());
  in.speed_mps = 8.0;
  in.accel_mps2 = -0.5;
  EgoStateMessage m = toEgoStateMessage(in, "map");
  const StampedEgoState out = fromEgoState(m.view());
  EXPECT_NEAR(out.stamp_s, 100.125, 1e-9);
  EXPECT_TRUE(out.pose_map.isApprox(in.pose_map, 1e-12));
  const risk::EgoState e = out.toRiskEgo();
  EXPECT_NEAR(e.position_m.x(), 3.0, 1e-12);
  EXPECT_NEAR(e.position_m.y(), -4.0, 1e-12);
  EXPECT_NEAR(e.yaw_rad, M_PI / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(e.speed_mps, 8.0);
  EXPECT_DOUBLE_EQ(e.accel_mps2, -0.5);
}

TEST(DdsEgoState, NormalisesSlightlyOffQuaternion) {
  EgoStateMessage m;
  m.qw = 1.02;  // norm 1.02: normalised to identity
  const StampedEgoState out = fromEgoState(m.view());
  EXPECT_TRUE(out.pose_map.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(DdsEgoState, RejectsNaNPosesAndBadSpeeds) {
  EgoStateMessage m;
  m.y_m = std::numeric_limits<double>::quiet_NaN();
  expectRejected([&] { fromEgoState(m.view()); }, "EgoState.pose.position.y");
  m = EgoStateMessage{};
  m.qz = std::numeric_limits<double>::infinity();
  expectRejected([&] { fromEgoState(m.view()); }, "EgoState.pose.orientation");
  m = EgoStateMessage{};
  m.qw = 0.0;  // zero quaternion
  expectRejected([&] { fromEgoState(m.view()); }, "EgoState.pose.orientation");
  m = EgoStateMessage{};
  m.speed_mps = -1.0;
  expectRejected([&] { fromEgoState(m.view()); }, "EgoState.speed_mps");
  m = EgoStateMessage{};
  m.acceleration_mps2 = std::numeric_limits<double>::quiet_NaN();
  expectRejected([&] { fromEgoState(m.view()); }, "EgoState.acceleration_mps2");
}

}  // namespace
}  // namespace srq::dds

namespace srq::dds {
namespace {

OdometryMessage goodOdometry() {
  OdometryMessage m;
  m.header = {12.5, "map"};
  m.child_frame_id = "base_link";
  m.x_m = 10.0;
  m.y_m = -4.0;
  m.z_m = 0.5;
  // 90 deg yaw: q = (0, 0, sin 45, cos 45).
  m.qz = std::sqrt(0.5);
  m.qw = std::sqrt(0.5);
  m.vx_mps = 7.5;
  return m;
}

TEST(DdsOdometry, PoseTwistAndStamp) {
  OdometryMessage m = goodOdometry();
  const StampedEgoState e = fromOdometry(m.view(), {"map", "base_link"});
  EXPECT_DOUBLE_EQ(e.stamp_s, 12.5);
  EXPECT_NEAR(e.pose_map.translation().x(), 10.0, 1e-12);
  EXPECT_NEAR(e.pose_map.translation().y(), -4.0, 1e-12);
  EXPECT_NEAR(e.toRiskEgo().yaw_rad, M_PI / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(e.speed_mps, 7.5);   // twist.linear.x in the child frame
  EXPECT_DOUBLE_EQ(e.accel_mps2, 0.0);  // Odometry has no acceleration
}

TEST(DdsOdometry, ReversingPlansFromStandstill) {
  OdometryMessage m = goodOdometry();
  m.vx_mps = -1.2;
  EXPECT_DOUBLE_EQ(fromOdometry(m.view(), {"map", "base_link"}).speed_mps, 0.0);
}

TEST(DdsOdometry, RejectsWrongFramesAndNaNs) {
  const OdometryFrames frames{"map", "base_link"};
  {
    OdometryMessage m = goodOdometry();
    m.header.frame_id = "odom";
    expectRejected([&] { fromOdometry(m.view(), frames); }, "Odometry.header.frame_id");
  }
  {
    OdometryMessage m = goodOdometry();
    m.child_frame_id = "lidar";
    expectRejected([&] { fromOdometry(m.view(), frames); }, "Odometry.child_frame_id");
  }
  {
    OdometryMessage m = goodOdometry();
    m.y_m = std::numeric_limits<double>::quiet_NaN();
    expectRejected([&] { fromOdometry(m.view(), frames); }, "Odometry.pose.pose.position.y");
  }
  {
    OdometryMessage m = goodOdometry();
    m.qw = std::numeric_limits<double>::infinity();
    expectRejected([&] { fromOdometry(m.view(), frames); }, "Odometry.pose.pose.orientation");
  }
  {
    OdometryMessage m = goodOdometry();
    m.qz = 0.0;
    m.qw = 0.1;  // norm 0.1: not a rotation
    expectRejected([&] { fromOdometry(m.view(), frames); }, "Odometry.pose.pose.orientation");
  }
  {
    OdometryMessage m = goodOdometry();
    m.vx_mps = std::numeric_limits<double>::quiet_NaN();
    expectRejected([&] { fromOdometry(m.view(), frames); }, "Odometry.twist.twist.linear.x");
  }
}

}  // namespace
}  // namespace srq::dds

namespace srq::dds {
namespace {

// A 3 x 2 raster at 0.5 m with its corner at (10, 20): every cell a different risk, one of each
// visibility state.
struct SmallRasters {
  VisibilityGrid vis;
  FloatGrid risk;
  SmallRasters() {
    GridGeometry g;
    g.origin_m = Position2d(10.0, 20.0);
    g.resolution_m = 0.5;
    g.width = 3;
    g.height = 2;
    vis.geometry = g;
    vis.cells = {CellState::kVisible,  CellState::kOccupied, CellState::kOccluded,
                 CellState::kOccluded, CellState::kVisible,  CellState::kOccluded};
    risk = FloatGrid::zeros(g);
    risk.values = {0.0F, 0.0F, 0.0F, 2.5F, 0.01F, 40.0F};
  }
};

// The planner's side: fromGridMap undoes toGridMap (geometry, raster order, the class layers),
// and rejects what it cannot read, naming the field.
TEST(DdsGridMap, FromGridMapRoundTripsTheRiskLayers) {
  SmallRasters s;
  FloatGrid veh = s.risk;
  FloatGrid ped = FloatGrid::zeros(s.risk.geometry);
  ped.values = {1.0F, 2.0F, 3.0F, 4.0F, 5.0F, 6.0F};
  GridMapMessage m = toGridMap(s.vis, s.risk, {7.0, "map"}, &veh, &ped);
  const StampedRiskGrid g = fromGridMap(m.view());
  EXPECT_DOUBLE_EQ(g.stamp_s, 7.0);
  EXPECT_EQ(g.frame_id, "map");
  EXPECT_EQ(g.layers.geometry.width, 3);
  EXPECT_EQ(g.layers.geometry.height, 2);
  EXPECT_NEAR(g.layers.geometry.origin_m.x(), 10.0, 1e-12);
  EXPECT_NEAR(g.layers.geometry.origin_m.y(), 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.layers.geometry.resolution_m, 0.5);
  EXPECT_EQ(g.layers.risk, s.risk.values);
  EXPECT_EQ(g.layers.vehicle_risk, veh.values);
  EXPECT_EQ(g.layers.pedestrian_risk, ped.values);
  // Without class layers: risk only.
  GridMapMessage plain = toGridMap(s.vis, s.risk, {7.0, "map"});
  const StampedRiskGrid p = fromGridMap(plain.view());
  EXPECT_FALSE(p.layers.hasClassLayers());
  EXPECT_EQ(p.layers.risk, s.risk.values);
  EXPECT_THROW((void)toGridMap(s.vis, s.risk, {7.0, "map"}, &veh, nullptr), InvalidArgument);
}

// The route grid: the class layers of the window only, placed by the window, read back by
// fromGridMap as the cropped raster.
TEST(DdsGridMap, RouteGridCarriesTheWindowOfTheClassLayers) {
  SmallRasters s;  // 3 x 2 cells of 0.5 m from (10, 20)
  FloatGrid veh = s.risk;
  FloatGrid ped = FloatGrid::zeros(s.risk.geometry);
  ped.values = {1.0F, 2.0F, 3.0F, 4.0F, 5.0F, 6.0F};
  GridMapMessage m = toRouteGridMap(veh, ped, {CellIndex(1, 0), CellIndex(2, 1)}, {7.0, "map"});
  EXPECT_EQ(m.layers, (std::vector<std::string>{"vehicle_risk", "pedestrian_risk"}));
  EXPECT_EQ(m.size_x, 2u);
  EXPECT_EQ(m.size_y, 2u);
  EXPECT_DOUBLE_EQ(m.center_x_m, 11.0);  // cells x 1..2: [10.5, 11.5]
  EXPECT_DOUBLE_EQ(m.center_y_m, 20.5);
  const StampedRiskGrid g = fromGridMap(m.view());
  EXPECT_NEAR(g.layers.geometry.origin_m.x(), 10.5, 1e-12);
  EXPECT_NEAR(g.layers.geometry.origin_m.y(), 20.0, 1e-12);
  EXPECT_EQ(g.layers.vehicle_risk, (std::vector<float>{0.0F, 0.0F, 0.01F, 40.0F}));
  EXPECT_EQ(g.layers.pedestrian_risk, (std::vector<float>{2.0F, 3.0F, 5.0F, 6.0F}));
  EXPECT_TRUE(g.layers.risk.empty());
  EXPECT_THROW((void)toRouteGridMap(veh, ped, {}, {7.0, "map"}), InvalidArgument);
  FloatGrid other = FloatGrid::zeros(GridGeometry{{0.0, 0.0}, 0.5, 3, 2});
  EXPECT_THROW((void)toRouteGridMap(veh, other, {CellIndex(0, 0), CellIndex(1, 1)}, {7.0, "map"}),
               InvalidArgument);
}

TEST(DdsGridMap, FromGridMapRejectsWhatItCannotRead) {
  SmallRasters s;
  auto expectField = [&](const std::function<void(msg::GridMap&)>& spoil, const char* field) {
    GridMapMessage m = toGridMap(s.vis, s.risk, {7.0, "map"});
    msg::GridMap v = m.view();  // a shallow copy: the holder keeps the buffers
    spoil(v);
    try {
      (void)fromGridMap(v);
      ADD_FAILURE() << "expected ValidationError for " << field;
    } catch (const ValidationError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectField([](msg::GridMap& v) { v.info.resolution = 0.0; }, "GridMap.info.resolution");
  expectField([](msg::GridMap& v) { v.info.length_x = 1.3; }, "GridMap.info.length_x");
  expectField([](msg::GridMap& v) { v.info.pose.orientation.z = 0.7071; },
              "GridMap.info.pose.orientation");
  expectField([](msg::GridMap& v) { v.outer_start_index = 1; }, "GridMap.outer_start_index");
  expectField([](msg::GridMap& v) { v.data._length = 2; }, "GridMap.data");
  expectField([](msg::GridMap& v) { v.data._buffer[2].data._length = 5; },
              "GridMap.data[2] (risk).data");
  expectField([](msg::GridMap& v) { v.data._buffer[2].layout.dim._buffer[0].size = 9; },
              "GridMap.data[2] (risk).layout");
  expectField(
      [](msg::GridMap& v) {
        v.layers._length = 2;
        v.data._length = 2;
      },
      "GridMap.layers");
}

// grid_map's geometry: info.pose is the centre, index (0, 0) the cell of largest x and y, the
// position of index (r, c) is centre + length / 2 - (index + 0.5) resolution per axis, and the
// column-major data holds (r, c) at c * size_x + r.
TEST(DdsGridMap, GeometryLayoutAndLayersAsGridMapReadsThem) {
  SmallRasters s;
  GridMapMessage m = toGridMap(s.vis, s.risk, {7.0, "map"});
  const msg::GridMap& v = m.view();
  EXPECT_DOUBLE_EQ(v.info.resolution, 0.5);
  EXPECT_DOUBLE_EQ(v.info.length_x, 1.5);
  EXPECT_DOUBLE_EQ(v.info.length_y, 1.0);
  EXPECT_DOUBLE_EQ(v.info.pose.position.x, 10.75);
  EXPECT_DOUBLE_EQ(v.info.pose.position.y, 20.5);
  EXPECT_DOUBLE_EQ(v.info.pose.orientation.w, 1.0);
  ASSERT_EQ(v.layers._length, 3U);
  EXPECT_STREQ(v.layers._buffer[0], "visibility");
  EXPECT_STREQ(v.layers._buffer[1], "occupied");
  EXPECT_STREQ(v.layers._buffer[2], "risk");
  EXPECT_EQ(v.basic_layers._length, 0U);
  EXPECT_EQ(v.outer_start_index, 0);
  EXPECT_EQ(v.inner_start_index, 0);
  ASSERT_EQ(v.data._length, 3U);
  for (std::uint32_t l = 0; l < 3; ++l) {
    const msg::Float32MultiArray& a = v.data._buffer[l];
    ASSERT_EQ(a.layout.dim._length, 2U);
    EXPECT_STREQ(a.layout.dim._buffer[0].label, "column_index");
    EXPECT_EQ(a.layout.dim._buffer[0].size, 2U);  // columns = cells along y
    EXPECT_EQ(a.layout.dim._buffer[0].stride, 6U);
    EXPECT_STREQ(a.layout.dim._buffer[1].label, "row_index");
    EXPECT_EQ(a.layout.dim._buffer[1].size, 3U);  // rows = cells along x
    EXPECT_EQ(a.layout.dim._buffer[1].stride, 3U);
    EXPECT_EQ(a.layout.data_offset, 0U);
    ASSERT_EQ(a.data._length, 6U);
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 2; ++c) {
      const Position2d p(10.75 + 0.75 - (r + 0.5) * 0.5, 20.5 + 0.5 - (c + 0.5) * 0.5);
      const std::size_t cell = s.vis.geometry.linearIndex(*s.vis.geometry.cellOf(p));
      const std::size_t k = static_cast<std::size_t>(c) * 3 + static_cast<std::size_t>(r);
      EXPECT_EQ(v.data._buffer[2].data._buffer[k], s.risk.values[cell]) << r << "," << c;
      EXPECT_EQ(v.data._buffer[0].data._buffer[k],
                s.vis.cells[cell] == CellState::kVisible ? 1.0F : 0.0F);
      EXPECT_EQ(v.data._buffer[1].data._buffer[k],
                s.vis.cells[cell] == CellState::kOccupied ? 1.0F : 0.0F);
    }
  }
  // Index (0, 0) is the top-right cell (largest x and y): raster cell (2, 1), risk 40.
  EXPECT_EQ(v.data._buffer[2].data._buffer[0], 40.0F);
}

// With the occlusion memory's tracked rasters: two more layers after the class layers, 1 where
// the tracked raster is OCCLUDED (a phantom can still be there), in grid_map's reversed order; a
// cell the memory cleared reads visibility 0, occupied 0, phantom 0. fromGridMap ignores them.
TEST(DdsGridMap, TrackedPhantomSpaceLayersFollowTheClassLayers) {
  SmallRasters s;
  const FloatGrid veh = s.risk;
  const FloatGrid ped = FloatGrid::zeros(s.risk.geometry);
  VisibilityGrid tv = s.vis;
  tv.cells[2] = CellState::kVisible;  // occluded, cleared for vehicles only
  VisibilityGrid tp = s.vis;
  tp.cells[5] = CellState::kVisible;  // occluded, cleared for pedestrians only
  GridMapMessage m = toGridMap(s.vis, s.risk, {7.0, "map"}, &veh, &ped, {&tv, &tp});
  const msg::GridMap& v = m.view();
  ASSERT_EQ(v.layers._length, 7U);
  EXPECT_STREQ(v.layers._buffer[5], "phantom_vehicle_space");
  EXPECT_STREQ(v.layers._buffer[6], "phantom_pedestrian_space");
  ASSERT_EQ(v.data._length, 7U);
  // Raster cell i is data[5 - i]: occluded cells 2, 3, 5; vehicles cleared at 2, pedestrians at 5.
  const std::vector<float> want_v = {1.0F, 0.0F, 1.0F, 0.0F, 0.0F, 0.0F};  // cell 5, 4, ..., 0
  const std::vector<float> want_p = {0.0F, 0.0F, 1.0F, 1.0F, 0.0F, 0.0F};
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(v.data._buffer[5].data._buffer[k], want_v[k]) << k;
    EXPECT_EQ(v.data._buffer[6].data._buffer[k], want_p[k]) << k;
  }
  const StampedRiskGrid g = fromGridMap(v);
  EXPECT_EQ(g.layers.pedestrian_risk, ped.values);
  // Both or neither, on the raster's geometry.
  EXPECT_THROW(toGridMap(s.vis, s.risk, {7.0, "map"}, &veh, &ped, {&tv, nullptr}), InvalidArgument);
  tp.geometry.origin_m.y() += 0.5;
  EXPECT_THROW(toGridMap(s.vis, s.risk, {7.0, "map"}, &veh, &ped, {&tv, &tp}), InvalidArgument);
}

TEST(DdsGridMap, RejectsRastersOfDifferentGeometry) {
  SmallRasters s;
  s.risk.geometry.origin_m.x() += 0.5;
  EXPECT_THROW(toGridMap(s.vis, s.risk, {7.0, "map"}), InvalidArgument);
  EXPECT_THROW(toRiskCostmap(s.risk, s.vis, 10.0, {7.0, "map"}), InvalidArgument);
}

// cost = ceil(100 risk / 10) capped at 100, at least 1 for any risk; no risk: -1 occluded, 0 seen.
TEST(DdsRiskCostmap, ScalingAndUnknownCells) {
  SmallRasters s;
  OccupancyGridMessage m = toRiskCostmap(s.risk, s.vis, 10.0, {7.0, "map"});
  EXPECT_EQ(m.width, 3U);
  EXPECT_EQ(m.height, 2U);
  EXPECT_FLOAT_EQ(m.resolution_m, 0.5F);
  EXPECT_DOUBLE_EQ(m.origin_x_m, 10.0);
  EXPECT_DOUBLE_EQ(m.origin_y_m, 20.0);
  const std::vector<std::int8_t> want = {0, 0, -1, 25, 1, 100};
  EXPECT_EQ(m.data, want);
  s.risk.values[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(toRiskCostmap(s.risk, s.vis, 10.0, {7.0, "map"}).data[0], 100);
  EXPECT_THROW(toRiskCostmap(s.risk, s.vis, 0.0, {7.0, "map"}), InvalidArgument);
}

}  // namespace
}  // namespace srq::dds

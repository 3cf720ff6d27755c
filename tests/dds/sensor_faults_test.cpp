// srq-replay's fault plan (sensor_faults.hpp): parsing, the publication schedule each fault gives,
// and the two cloud edits, on hand-made inputs.
#include "srq/services/dds/sensor_faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

TEST(SensorFaults, ParsesKindFrameAndStallSeconds) {
  const SensorFault d = parseSensorFault("drop@3");
  EXPECT_EQ(d.kind, SensorFaultKind::kDrop);
  EXPECT_EQ(d.frame, 3U);
  EXPECT_EQ(parseSensorFault("duplicate@0").kind, SensorFaultKind::kDuplicate);
  EXPECT_EQ(parseSensorFault("swap@1").kind, SensorFaultKind::kSwap);
  EXPECT_EQ(parseSensorFault("sparse@1").kind, SensorFaultKind::kSparse);
  EXPECT_EQ(parseSensorFault("half@1").kind, SensorFaultKind::kHalfAzimuth);
  const SensorFault s = parseSensorFault("stall@7");
  EXPECT_EQ(s.kind, SensorFaultKind::kStall);
  EXPECT_DOUBLE_EQ(s.stall_s, 2.0);  // the documented default
  EXPECT_DOUBLE_EQ(parseSensorFault("stall@7:0.5").stall_s, 0.5);
  for (const char* bad : {"drop", "drop@", "drop@-1", "drop@x", "lose@1", "drop@1:2", "stall@1:0",
                          "stall@1:nan", "stall@1:2s", "@1"}) {
    EXPECT_THROW(parseSensorFault(bad), ConfigError) << bad;
  }
  try {
    parseSensorFault("lose@1");
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--fault 'lose@1': unknown fault 'lose'"),
              std::string::npos)
        << e.what();
  }
}

// (slot, frame, cloud, edit, pause) of each step.
std::vector<std::string> describe(const std::vector<ReplayStep>& steps) {
  std::vector<std::string> out;
  for (const ReplayStep& s : steps) {
    std::string d = std::to_string(s.slot) + ":" + std::to_string(s.frame);
    if (!s.cloud) {
      d += " ego-only";
    }
    if (s.edit == CloudEdit::kSparse) {
      d += " sparse";
    }
    if (s.edit == CloudEdit::kHalfAzimuth) {
      d += " half";
    }
    if (s.pause_before_s > 0.0) {
      d += " pause " + std::to_string(s.pause_before_s).substr(0, 3);
    }
    out.push_back(d);
  }
  return out;
}

TEST(SensorFaults, ScheduleOfEachFault) {
  using V = std::vector<std::string>;
  EXPECT_EQ(describe(replaySchedule(3, {})), (V{"0:0", "1:1", "2:2"}));
  EXPECT_EQ(describe(replaySchedule(3, {parseSensorFault("drop@1")})),
            (V{"0:0", "1:1 ego-only", "2:2"}));
  // The copy goes out in the same slot, right after the original.
  EXPECT_EQ(describe(replaySchedule(3, {parseSensorFault("duplicate@1")})),
            (V{"0:0", "1:1", "1:1", "2:2"}));
  // Frame 2's stamp goes out in slot 1, frame 1's after it in slot 2.
  EXPECT_EQ(describe(replaySchedule(4, {parseSensorFault("swap@1")})),
            (V{"0:0", "1:2", "2:1", "3:3"}));
  EXPECT_EQ(describe(replaySchedule(3, {parseSensorFault("sparse@0"), parseSensorFault("half@2")})),
            (V{"0:0 sparse", "1:1", "2:2 half"}));
  EXPECT_EQ(describe(replaySchedule(3, {parseSensorFault("stall@1:1.5")})),
            (V{"0:0", "1:1 pause 1.5", "2:2"}));
  EXPECT_THROW(replaySchedule(3, {parseSensorFault("drop@3")}), ConfigError);
  EXPECT_THROW(replaySchedule(3, {parseSensorFault("swap@2")}), ConfigError);  // no frame 3
  EXPECT_THROW(replaySchedule(3, {parseSensorFault("drop@1"), parseSensorFault("sparse@1")}),
               ConfigError);
  EXPECT_THROW(replaySchedule(3, {parseSensorFault("swap@0"), parseSensorFault("drop@1")}),
               ConfigError);
}

TEST(SensorFaults, SparseCloudKeepsTheFirstPoints) {
  srq::PointCloud c;
  for (int i = 0; i < 25; ++i) {
    c.xyz.emplace_back(static_cast<float>(i), 0.0F, 0.0F);
    c.intensity.push_back(static_cast<float>(i) / 100.0F);
  }
  const srq::PointCloud s = sparseCloud(c);
  ASSERT_EQ(s.size(), kSparseCloudPoints);
  EXPECT_EQ(s.xyz[9], srq::Point3f(9, 0, 0));
  ASSERT_TRUE(s.hasIntensity());
  EXPECT_FLOAT_EQ(s.intensity[9], 0.09F);
  EXPECT_EQ(sparseCloud(c, 100).size(), 25U);
}

TEST(SensorFaults, HalfCloudDropsTheLeftAzimuthsAboutTheSensor) {
  // Eight points at azimuths 0, 45, ..., 315 deg around a sensor at (1, 2, 1.5).
  const Eigen::Vector3d origin(1.0, 2.0, 1.5);
  srq::PointCloud c;
  for (int k = 0; k < 8; ++k) {
    const double a = k * std::numbers::pi / 4.0;
    c.xyz.emplace_back(static_cast<float>(origin.x() + 10.0 * std::cos(a)),
                       static_cast<float>(origin.y() + 10.0 * std::sin(a)), 0.0F);
  }
  const srq::PointCloud h = halfAzimuthCloud(c, origin);
  // [0, 180) deg is dropped: 0, 45, 90, 135; 180 (atan2 = pi), 225, 270, 315 stay.
  ASSERT_EQ(h.size(), 4U);
  for (const srq::Point3f& p : h.xyz) {
    EXPECT_LE(p.y(), origin.y() + 1e-4) << p.transpose();
  }
  EXPECT_NEAR(h.xyz[0].x(), origin.x() - 10.0, 1e-4);  // 180 deg
  EXPECT_FALSE(h.hasIntensity());
}

}  // namespace
}  // namespace srq::dds

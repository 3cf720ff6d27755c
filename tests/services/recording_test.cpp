#include "srq/services/recording.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "services/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::services {
namespace {

using test::TempDir;
using test::writeText;

// A recording of three frames (10.0, 10.1, 10.4 s), ego driving along +x at 5 m/s, yaw 0 -> 90
// deg between the first two pose rows (10.0, 10.2 s). Clouds in the sensor frame (KITTI style).
struct RecordingFixture : ::testing::Test {
  TempDir dir{"recording"};
  void SetUp() override {
    writeText(dir.file("a.bin"), std::string(16, '\0'));
    writeText(dir.file("b.bin"), std::string(16, '\0'));
    writeText(dir.file("c.pcd"), "not read by the loader");
    writeText(dir.file("lanes.yaml"), "version: 1\nlanes: []\n");
    writeText(dir.file("poses.csv"),
              "stamp_s,x,y,z,roll,pitch,yaw\n"
              "10.0,0,0,0,0,0,0\n"
              "10.2,1.0,0,0,0,0,1.5707963267948966\n"
              "10.4,2.0,0,0,0,0,1.5707963267948966\n"
              "10.6,3.0,0,0,0,0,1.5707963267948966\n");
  }
  void writeManifest(const std::string& extra_frames = "", const std::string& route = "[1, 2]",
                     const std::string& sensor = "{x: 1.0, z: 2.0, yaw: 0.5}") const {
    writeText(dir.file("recording.yaml"),
              "name: unit\n"
              "clouds:\n"
              "  format: kitti\n"
              "  files:\n"
              "    - {file: a.bin, stamp_s: 10.0}\n"
              "    - {file: b.bin, stamp_s: 10.1}\n"
              "    - {file: c.pcd, stamp_ns: 10400000000, format: pcd}\n" +
                  extra_frames +
                  "poses: {file: poses.csv}\n"
                  "sensor: " +
                  sensor +
                  "\n"
                  "lane_map: {file: lanes.yaml, format: yaml}\n"
                  "route: " +
                  route + "\n");
  }
  std::string loadError() const {
    try {
      loadRecording(dir.path().string());
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(RecordingFixture, ResolvesFramesPosesSpeedsAndSensor) {
  writeManifest();
  const Recording rec = loadRecording(dir.path().string());
  EXPECT_EQ(rec.name, "unit");
  ASSERT_EQ(rec.frames.size(), 3u);
  EXPECT_EQ(rec.frames[0].cloud_file, dir.file("a.bin"));
  EXPECT_EQ(rec.frames[0].format, mapping::CloudFormat::kKitti);
  EXPECT_EQ(rec.frames[2].format, mapping::CloudFormat::kPcd);
  EXPECT_DOUBLE_EQ(rec.frames[2].stamp_s, 10.4);
  EXPECT_EQ(rec.route, (std::vector<LaneId>{1, 2}));
  EXPECT_EQ(rec.lane_map.format, LaneMapFormat::kYaml);
  EXPECT_EQ(rec.lane_map.file, dir.file("lanes.yaml"));
  // Frame 1 lies halfway between pose rows 0 and 1: x = 0.5, yaw = 45 deg (slerp).
  EXPECT_NEAR(rec.frames[1].ego_pose_map.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(rec.frames[1].yaw_rad, std::numbers::pi / 4, 1e-9);
  // Speed of the pose segment: 1 m / 0.2 s = 5 m/s; constant speed -> zero acceleration.
  for (const auto& f : rec.frames) {
    EXPECT_NEAR(f.speed_mps, 5.0, 1e-9);
    EXPECT_NEAR(f.accel_mps2, 0.0, 1e-9);
  }
  // Clouds in the sensor frame: pose T_map_ego T_ego_sensor, origin at the cloud origin.
  EXPECT_FALSE(rec.clouds_in_ego_frame);
  EXPECT_TRUE(rec.sensorOriginCloud().isZero());
  const Eigen::Isometry3d cloud0 = rec.cloudPoseMap(rec.frames[0]);
  EXPECT_NEAR(cloud0.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(cloud0.translation().z(), 2.0, 1e-12);
  const Eigen::Vector3d fwd = cloud0.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(fwd.y(), fwd.x()), 0.5, 1e-12);
}

TEST_F(RecordingFixture, Av2StyleCsvsAndEgoFrameClouds) {
  writeText(dir.file("calib.csv"),
            "sensor_name,qw,qx,qy,qz,tx_m,ty_m,tz_m\n"
            "up_lidar,1,0,0,0,1.35,0,1.64\n");
  writeText(dir.file("poses_av2.csv"),
            "timestamp_ns,qw,qx,qy,qz,tx_m,ty_m,tz_m,pose_timestamp_ns\n"
            "1000000000,1,0,0,0,5,6,7,1000000000\n");
  writeText(dir.file("recording.yaml"),
            "clouds:\n"
            "  frame: ego\n"
            "  files: [{file: a.bin, stamp_ns: 1000000000}]\n"
            "poses: {file: poses_av2.csv}\n"
            "sensor: {file: calib.csv, name: up_lidar}\n"
            "lane_map: {file: lanes.yaml, format: av2}\n"
            "route: [7]\n"
            "ego: {length_m: 5.0, width_m: 2.0, center_x_m: 2.0}\n");
  const Recording rec = loadRecording(dir.file("recording.yaml"));
  EXPECT_EQ(rec.name, dir.path().filename().string());
  ASSERT_EQ(rec.frames.size(), 1u);
  EXPECT_TRUE(rec.clouds_in_ego_frame);
  EXPECT_TRUE(rec.sensorOriginCloud().isApprox(Position3d(1.35, 0, 1.64)));
  EXPECT_TRUE(rec.cloudPoseMap(rec.frames[0]).translation().isApprox(Eigen::Vector3d(5, 6, 7)));
  EXPECT_EQ(rec.frames[0].speed_mps, 0.0);  // a single pose: no motion to derive a speed from
  // The vehicle centre lies 2 m ahead of the pose origin along the heading (+x here).
  const risk::EgoState ego = rec.egoState(rec.frames[0]);
  EXPECT_TRUE(ego.position_m.isApprox(Position2d(7, 6)));
  EXPECT_EQ(ego.length_m, 5.0);
  EXPECT_EQ(ego.width_m, 2.0);
}

TEST_F(RecordingFixture, SpeedsFileOverridesDerivedSpeeds) {
  writeText(dir.file("speeds.csv"), "stamp_s,speed_mps,accel_mps2\n10.0,2,0.5\n10.4,4,0.5\n");
  writeManifest();
  writeText(dir.file("recording.yaml"),
            test::readText(dir.file("recording.yaml")) + "speeds: {file: speeds.csv}\n");
  const Recording rec = loadRecording(dir.path().string());
  EXPECT_NEAR(rec.frames[0].speed_mps, 2.0, 1e-12);
  EXPECT_NEAR(rec.frames[1].speed_mps, 2.5, 1e-12);
  EXPECT_NEAR(rec.frames[2].speed_mps, 4.0, 1e-12);
  EXPECT_NEAR(rec.frames[1].accel_mps2, 0.5, 1e-12);
}

// `route: auto` leaves the route to resolveAutoRoute: the frames' poses (vehicle centre, heading)
// matched on the lane map. Lane 1 runs (-10,0) -> (10,0), lane 2 continues to (30,0).
TEST_F(RecordingFixture, RouteAutoIsResolvedFromTheFramePoses) {
  writeManifest("", "auto");
  writeText(dir.file("poses.csv"),
            "stamp_s,x,y,z,roll,pitch,yaw\n10.0,0,0,0,0,0,0\n10.4,12.0,0.2,0,0,0,0\n");
  Recording rec = loadRecording(dir.path().string());
  EXPECT_TRUE(rec.route_auto);
  EXPECT_TRUE(rec.route.empty());
  std::vector<Lane> lanes(2);
  lanes[0] = Lane{1, Polyline({{-10, 0}, {10, 0}}), 3.5, 13.9, {2}, {}, false};
  lanes[1] = Lane{2, Polyline({{10, 0}, {30, 0}}), 3.5, 13.9, {}, {}, false};
  const LaneMap map(std::move(lanes));
  // Frames at x = 0, 3 (10.1 s) and 12 (10.4 s): lanes 1, 1, 2.
  const RouteMatch m = resolveAutoRoute(rec, map);
  EXPECT_EQ(rec.route, (std::vector<LaneId>{1, 2}));
  EXPECT_EQ(m.pose_lane_ids, (std::vector<LaneId>{1, 1, 2}));

  // The last frame turned across the lanes: a gap naming the manifest, frame and stamp.
  writeText(dir.file("poses.csv"),
            "stamp_s,x,y,z,roll,pitch,yaw\n10.0,0,0,0,0,0,0\n"
            "10.3,9.0,0,0,0,0,0\n10.4,12.0,0,0,0,0,1.5707963267948966\n");
  rec = loadRecording(dir.path().string());
  try {
    (void)resolveAutoRoute(rec, map);
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    EXPECT_NE(std::string(e.what()).find("recording.yaml: route auto: frame 2 (stamp 10.400 s)"),
              std::string::npos)
        << e.what();
  }
  writeManifest("", "automatic");
  EXPECT_NE(loadError().find("route: must be a list of lane ids or auto"), std::string::npos)
      << loadError();
}

TEST_F(RecordingFixture, ErrorsNameTheFileAndKey) {
  EXPECT_NE(loadError().find("recording.yaml: no recording manifest"), std::string::npos);

  writeManifest("    - {file: missing.bin, stamp_s: 10.5}\n");
  EXPECT_NE(loadError().find("clouds.files[3].file: no such file"), std::string::npos);

  writeManifest("    - {file: a.bin, stamp_s: 10.5, colour: red}\n");
  EXPECT_NE(loadError().find("unknown key(s): clouds.files[3].colour"), std::string::npos)
      << loadError();

  writeManifest("    - {file: a.bin, stamp_s: 10.2}\n");
  EXPECT_NE(loadError().find("clouds.files[3].stamp_s: stamps must be strictly increasing"),
            std::string::npos);

  writeManifest("    - {file: a.bin, stamp_s: 11.0}\n");
  const std::string span = loadError();
  EXPECT_NE(span.find("clouds.files[3]"), std::string::npos) << span;
  EXPECT_NE(span.find("outside the poses' span"), std::string::npos) << span;

  writeManifest("", "[]");
  EXPECT_NE(loadError().find("route: must name at least one lane id"), std::string::npos);

  writeManifest("", "[1, 2]", "{x: 1, qw: 1}");
  // Which of qx, qy, qz is named first depends on evaluation order; each is required.
  EXPECT_NE(loadError().find(": is required"), std::string::npos) << loadError();
  EXPECT_NE(loadError().find("recording.yaml: sensor.q"), std::string::npos) << loadError();

  // A NaN mounting would put every ray's origin nowhere: rejected by name.
  writeManifest("", "[1, 2]", "{x: 1, yaw: .nan}");
  EXPECT_NE(loadError().find("recording.yaml: sensor.roll/pitch/yaw: must be finite"),
            std::string::npos)
      << loadError();
  writeManifest("", "[1, 2]", "{x: .inf}");
  EXPECT_NE(loadError().find("sensor.x/y/z: must be finite"), std::string::npos) << loadError();

  writeManifest();
  writeText(dir.file("poses.csv"), "stamp_s,x,y,z,roll,pitch,yaw\n10.0,0,0,zero,0,0,0\n");
  EXPECT_NE(loadError().find("poses.csv: line 2: 'zero' is not a finite number"),
            std::string::npos);
  writeText(dir.file("poses.csv"), "stamp_s,x,y,z\n10.0,0,0,0\n");
  EXPECT_NE(loadError().find("poses.csv: missing orientation columns"), std::string::npos);

  EXPECT_THROW(loadRecording(dir.path().string()), ParseError);
}

// Found with tests/fuzz (fuzz_recording): a file name longer than the OS allows (ENAMETOOLONG)
// made std::filesystem::is_regular_file throw filesystem_error out of the loader; it is a missing
// file like any other, named with its key. Likewise a path through a regular file (ENOTDIR).
TEST_F(RecordingFixture, UnopenablePathsAreMissingFilesNamedWithTheirKey) {
  const std::string too_long(300, 'x');
  writeText(dir.file("recording.yaml"),
            "name: unit\nclouds: {format: kitti, files: [{file: a.bin, stamp_s: 10.0}]}\n"
            "poses: {file: poses.csv}\nsensor: {x: 1.0}\n"
            "lane_map: {file: " +
                too_long + ".yaml, format: yaml}\nroute: [1]\n");
  const std::string lanes = loadError();
  EXPECT_NE(lanes.find("lane_map.file: no such file"), std::string::npos) << lanes;

  writeManifest("    - {file: " + too_long + ".bin, stamp_s: 10.5}\n");
  EXPECT_NE(loadError().find("clouds.files[3].file: no such file"), std::string::npos)
      << loadError();
  writeManifest("    - {file: a.bin/inside.bin, stamp_s: 10.5}\n");
  EXPECT_NE(loadError().find("clouds.files[3].file: no such file"), std::string::npos)
      << loadError();
  EXPECT_THROW(loadRecording(dir.file(too_long + "/recording.yaml")), IoError);
}

// Found with tests/fuzz (fuzz_pose_csv): a repeated header name made a short row pass the cell
// count check, and the stamp was then read past the end of the row (heap-buffer-overflow).
TEST(PoseCsv, RepeatedColumnNameIsAParseError) {
  TempDir dir{"pose_csv"};
  const std::string path = dir.file("dup.csv");
  writeText(path, "stamp_s,x,stamp_s\n1,2\n");
  try {
    readPoseCsv(path);
    ADD_FAILURE() << "no exception";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": line 1: column 'stamp_s' appears twice"),
              std::string::npos)
        << e.what();
  }
}

TEST(InterpolatePose, ToleranceAtTheEnds) {
  std::vector<StampedPose> poses(2);
  poses[0].stamp_s = 1.0;
  poses[1].stamp_s = 2.0;
  poses[1].pose.translation() = Eigen::Vector3d(10, 0, 0);
  EXPECT_NEAR(interpolatePose(poses, 1.25, 0.0, "t").translation().x(), 2.5, 1e-12);
  EXPECT_NEAR(interpolatePose(poses, 2.005, 0.01, "t").translation().x(), 10.0, 1e-12);
  EXPECT_THROW(interpolatePose(poses, 2.02, 0.01, "t"), InputError);
  EXPECT_THROW(interpolatePose(poses, 0.5, 0.01, "t"), InputError);
}

}  // namespace
}  // namespace srq::services

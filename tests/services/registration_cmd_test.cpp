// Misregistered scenes on the real samples: `srq risk`, `srq process` and `srq plan` (the real
// srq binary, SRQ_BINARY) report them as `misregistered`, exit 4 and give the stop limit; the
// correctly registered samples stay `ok`. Also the srq risk -> srq plan hand-over (plan_input.yaml)
// and the per-method thresholds.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "services/run_cli.hpp"
#include "services/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/registration.hpp"

namespace srq {
namespace {

namespace fs = std::filesystem;
using test::readText;
using test::TempDir;
using test::writeText;

const std::string kData = SRQ_DATA_DIR;
const std::string kAv2Scenario = SRQ_SOURCE_DIR "/tests/risk/scenarios/av2_7fab2350.yaml";

using RunResult = test::CliResult;

RunResult runSrq(const std::vector<std::string>& args, const TempDir& dir) {
  return test::runCli(SRQ_BINARY, args, dir);
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) {
    s.replace(p, from.size(), to);
  }
}

/// The bundled AV2 scenario with absolute paths and `edits` applied (from -> to).
std::string av2Scenario(const TempDir& dir,
                        const std::vector<std::pair<std::string, std::string>>& edits,
                        const std::string& extra = "") {
  std::string s = readText(kAv2Scenario);
  replaceAll(s, "../../../", std::string(SRQ_SOURCE_DIR) + "/");
  for (const auto& [from, to] : edits) {
    EXPECT_NE(s.find(from), std::string::npos) << from;
    replaceAll(s, from, to);
  }
  const std::string path = dir.file("scenario.yaml");
  writeText(path, s + extra);
  return path;
}

const std::string kEgoXy = "position_m: [5223.81375744, 2385.37305919]";
const std::string kRoute = "route: [38114426, 38114349, 38114428, 38114332, 38109824]";

/// Lanelet2 (Karlsruhe example map) with a real KITTI scan placed on lanelet 45154, 60 m along it.
std::string lanelet2Scenario(const TempDir& dir, double origin_lat_deg) {
  std::ostringstream s;
  s << "version: 1\nlane_map:\n  path: " << kData << "/lanelet2/mapping_example.osm\n"
    << "  format: lanelet2\n  origin_lat_deg: " << origin_lat_deg << "\n  origin_lon_deg: 8.4\n"
    << "route: [45154]\nego:\n  position_m: [1066.602, 617.037]\n  yaw_rad: 2.8159\n"
    << "  speed_mps: 5.0\nvisibility:\n  clouds:\n    - path: " << kData
    << "/kitti_raw/0000000000.bin\n      format: kitti\n"
    << "      pose: {xyz_m: [1066.602, 617.037, 1.73], rpy_rad: [0, 0, 2.8159]}\n";
  const std::string path = dir.file("lanelet2.yaml");
  writeText(path, s.str());
  return path;
}

void expectMisregistered(const RunResult& r, const TempDir& dir, const std::string& issue) {
  EXPECT_EQ(r.status, 4) << r.out << r.err;
  EXPECT_NE(r.out.find("status:       misregistered"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("reason:       " + issue), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("misregistered"), std::string::npos) << r.err;
  const std::string input = readText(dir.file("out/plan_input.yaml"));
  EXPECT_NE(input.find("status: misregistered"), std::string::npos) << input;
  // No risk outputs that could be read as an assessment.
  EXPECT_FALSE(fs::exists(dir.file("out/route_risk.csv")));
  EXPECT_FALSE(fs::exists(dir.file("out/risk.tiff")));
  EXPECT_TRUE(fs::exists(dir.file("out/risk.png")));
}

TEST(Registration, CorrectAv2SampleIsOkAndWritesThePlanInput) {
  TempDir dir("reg_ok");
  const RunResult r =
      runSrq({"risk", "--scenario", av2Scenario(dir, {}), "--out", dir.file("out")}, dir);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("status:       ok"), std::string::npos) << r.out;
  const std::string input = readText(dir.file("out/plan_input.yaml"));
  EXPECT_NE(input.find("status: ok"), std::string::npos);
  EXPECT_NE(input.find("route: [38114426, 38114349, 38114428, 38114332, 38109824]"),
            std::string::npos)
      << input;
  EXPECT_NE(input.find("route_s_m: 23.05"), std::string::npos) << input;  // as printed by srq risk
  EXPECT_TRUE(fs::exists(dir.file("out/route_risk.csv")));
}

TEST(Registration, EgoFiveKilometresFromTheMap) {
  TempDir dir("reg_far");
  const RunResult r =
      runSrq({"risk", "--scenario",
              av2Scenario(dir, {{kEgoXy, "position_m: [5223.81375744, 7385.37305919]"}}), "--out",
              dir.file("out")},
             dir);
  expectMisregistered(r, dir, "");
}

TEST(Registration, EgoHeadingAgainstItsLane) {
  TempDir dir("reg_against");
  // -0.5664 + pi: the same place, driving the other way.
  const RunResult r =
      runSrq({"risk", "--scenario", av2Scenario(dir, {{"yaw_rad: -0.5664", "yaw_rad: 2.5752"}}),
              "--out", dir.file("out")},
             dir);
  expectMisregistered(r, dir, "against_route");
}

TEST(Registration, PosesShiftedToAnotherFrame) {
  TempDir dir("reg_shifted");
  // Ego and cloud 300 m east and 200 m south (e.g. UTM vs the city frame): consistent with each
  // other, not with the map.
  const RunResult r =
      runSrq({"risk", "--scenario",
              av2Scenario(dir, {{"5223.81375744, 2385.37305919", "5523.81375744, 2185.37305919"}}),
              "--out", dir.file("out")},
             dir);
  expectMisregistered(r, dir, "off_route");
}

TEST(Registration, CloudThatDoesNotCoverTheLanes) {
  TempDir dir("reg_cloud");
  // The ego is right, the cloud pose 100 m away: the raster observes none of the ego's lanes.
  const RunResult r =
      runSrq({"risk", "--scenario",
              av2Scenario(dir, {{"xyz_m: [5223.81375744, 2385.37305919, 69.0697341039]",
                                 "xyz_m: [5323.81375744, 2385.37305919, 69.0697341039]"}}),
              "--out", dir.file("out")},
             dir);
  expectMisregistered(r, dir, "no_lane_overlap");
}

TEST(Registration, RouteStartingFarAheadOfTheEgo) {
  TempDir dir("reg_ahead");
  const RunResult r =
      runSrq({"risk", "--scenario", av2Scenario(dir, {{kRoute, "route: [38114332, 38109824]"}}),
              "--out", dir.file("out")},
             dir);
  expectMisregistered(r, dir, "route_starts_ahead");
}

TEST(Registration, RouteStartingFarBehindTheEgo) {
  TempDir dir("reg_behind");
  // The route starts 23 m behind the ego; with a 10 m tolerance that is too far.
  const RunResult r = runSrq(
      {"risk", "--scenario", av2Scenario(dir, {}, "registration: {max_start_behind_m: 10.0}\n"),
       "--out", dir.file("out")},
      dir);
  expectMisregistered(r, dir, "route_far_behind");
}

TEST(Registration, Lanelet2MapWithTheRightAndAWrongProjectionOrigin) {
  {
    TempDir dir("reg_l2_ok");
    const RunResult r =
        runSrq({"risk", "--scenario", lanelet2Scenario(dir, 49.0), "--out", dir.file("out")}, dir);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("status:       ok"), std::string::npos) << r.out;
  }
  {
    TempDir dir("reg_l2_wrong");
    // 0.01 deg of latitude: the map lands ~1.1 km north of where the poses are.
    const RunResult r =
        runSrq({"risk", "--scenario", lanelet2Scenario(dir, 49.01), "--out", dir.file("out")}, dir);
    expectMisregistered(r, dir, "");
  }
}

TEST(Registration, ProcessMarksShiftedPosesMisregisteredWithTheStopLimit) {
  TempDir dir("reg_process");
  std::string manifest = readText(kData + "/samples/av2_7fab2350/recording.yaml");
  replaceAll(manifest, "../../av2_7fab2350", kData + "/av2_7fab2350");
  // The same poses 3 km west, 1 km north.
  std::istringstream poses(readText(kData + "/av2_7fab2350/sweep_poses_city_SE3_egovehicle.csv"));
  std::ostringstream shifted;
  std::string line;
  std::getline(poses, line);
  shifted << line << "\n";  // timestamp_ns,qw,qx,qy,qz,tx_m,ty_m,tz_m,pose_timestamp_ns
  while (std::getline(poses, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) {
      f.push_back(c);
    }
    ASSERT_EQ(f.size(), 9U);
    f[5] = std::to_string(std::stod(f[5]) - 3000.0);
    f[6] = std::to_string(std::stod(f[6]) + 1000.0);
    for (std::size_t k = 0; k < f.size(); ++k) {
      shifted << (k > 0 ? "," : "") << f[k];
    }
    shifted << "\n";
  }
  writeText(dir.file("shifted_poses.csv"), shifted.str());
  replaceAll(manifest, kData + "/av2_7fab2350/sweep_poses_city_SE3_egovehicle.csv",
             dir.file("shifted_poses.csv"));
  writeText(dir.file("recording.yaml"), manifest);

  const RunResult r = runSrq(
      {"process", "--recording", dir.file("recording.yaml"), "--out", dir.file("out"), "--quiet"},
      dir);
  EXPECT_EQ(r.status, 4) << r.out << r.err;
  EXPECT_NE(r.out.find("0 failed, 2 misregistered"), std::string::npos) << r.out;
  std::istringstream csv(readText(dir.file("out/frames.csv")));
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) {
      f.push_back(c);
    }
    ASSERT_GE(f.size(), 8U);
    EXPECT_EQ(f[2], "misregistered") << line;
    EXPECT_EQ(std::stod(f[6]), 0.0) << line;  // speed_limit_mps: stop
    EXPECT_EQ(std::stod(f[7]), 0.0) << line;  // min_limit_ahead_mps
  }
  EXPECT_EQ(rows, 2);
}

TEST(Registration, ProcessKeepsTheBundledSampleOk) {
  TempDir dir("reg_process_ok");
  const RunResult r = runSrq({"process", "--recording", kData + "/samples/av2_7fab2350", "--out",
                              dir.file("out"), "--quiet"},
                             dir);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("0 failed, 0 misregistered"), std::string::npos) << r.out;
  const std::string csv = readText(dir.file("out/frames.csv"));
  EXPECT_NE(csv.find(",ok,"), std::string::npos);
  EXPECT_EQ(csv.find("misregistered"), std::string::npos);
}

// The pure check on the real AV2 map: the numbers behind the verdicts above.
TEST(Registration, CheckMeasuresTheEgoAgainstTheRoute) {
  const LaneMap map =
      loadLaneMap(kData +
                      "/av2_7fab2350/"
                      "log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json",
                  LaneMapFormat::kAv2);
  const Route route = Route::build(map, {38114426, 38114349, 38114428, 38114332, 38109824});
  risk::EgoState ego;
  ego.position_m = Position2d(5223.81375744, 2385.37305919);
  ego.yaw_rad = -0.5664;
  const VisibilityGrid visible = VisibilityGrid::filled(
      GridGeometry::centeredOn(ego.position_m, 100.0, 100.0, 0.2), CellState::kVisible);
  const risk::RegistrationOptions opt;
  const risk::RegistrationCheck ok = risk::checkRegistration(map, route, visible, ego, opt);
  EXPECT_TRUE(ok.ok()) << ok.reason;
  EXPECT_NEAR(ok.ego_route_s_m, 23.05, 0.01);
  EXPECT_DOUBLE_EQ(ok.observed_lane_fraction, 1.0);
  EXPECT_GT(ok.lane_samples, 50U);

  // The same raster but everything unobserved: absence of evidence is not a lane overlap.
  const VisibilityGrid occluded = VisibilityGrid::filled(visible.geometry, CellState::kOccluded);
  EXPECT_EQ(risk::checkRegistration(map, route, occluded, ego, opt).issue,
            risk::RegistrationIssue::kNoLaneOverlap);

  // Sideways by half the lane width + the tolerance + 0.5 m: off the route.
  risk::EgoState side = ego;
  const double off = ok.half_width_m + opt.lateral_tolerance_m + 0.5;
  const Vector2d normal(std::sin(0.5664), std::cos(0.5664));  // left of heading -0.5664
  side.position_m = ego.position_m + (off - ok.ego_route_d_m) * normal;
  const risk::RegistrationCheck s = risk::checkRegistration(map, route, visible, side, opt);
  EXPECT_EQ(s.issue, risk::RegistrationIssue::kOffRoute) << s.reason;

  risk::RegistrationOptions bad;
  bad.min_observed_lane_fraction = 1.5;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why.rfind("min_observed_lane_fraction", 0), 0U) << why;
  EXPECT_THROW(risk::checkRegistration(map, route, visible, ego, bad), InvalidArgument);
}

// ---- srq risk -> srq plan -------------------------------------------------------------------

/// Runs srq risk on the AV2 scenario into dir/out; returns the ego's route s from plan_input.
void riskInto(const TempDir& dir, const std::string& method = "srq") {
  const RunResult r = runSrq(
      {"risk", "--scenario", av2Scenario(dir, {}), "--out", dir.file("out"), "--method", method},
      dir);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
}

std::vector<std::vector<double>> readCsv(const std::string& path) {
  std::istringstream in(readText(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) {
      row.push_back(std::stod(c));
    }
    rows.push_back(row);
  }
  return rows;
}

TEST(PlanInput, PlanStartsAtTheEgoWithTheRouteLimits) {
  TempDir dir("plan_input");
  riskInto(dir);
  // v0 1 m/s: the scenario's 5 m/s cannot slow for the 3.3 m/s curvature limit 3 m ahead.
  const RunResult r =
      runSrq({"plan", "--route-risk", dir.file("out/route_risk.csv"), "--v0", "1", "--out",
              dir.file("profile.csv"), "--limits-out", dir.file("limits.csv")},
             dir);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("curvature and lane limits from the route"), std::string::npos) << r.out;
  const auto profile = readCsv(dir.file("profile.csv"));
  ASSERT_FALSE(profile.empty());
  EXPECT_NEAR(profile.front()[1], 23.05, 0.01);  // s0 = the ego's route s, not 0
  // The curvature limit of the left turn: below the 6.98 m/s risk limit somewhere after s = 25.
  const auto limits = readCsv(dir.file("limits.csv"));
  double min_after = 1e9;
  for (const auto& row : limits) {
    if (row[0] > 25.0 && row[0] < 34.0) {
      min_after = std::min(min_after, row[1]);
    }
  }
  EXPECT_LT(min_after, 4.0);
  // Without the plan input: road limit only (13.89 m/s outside the risk cluster) and s0 = 0.
  const RunResult bare = runSrq({"plan", "--route-risk", dir.file("out/route_risk.csv"), "--v0",
                                 "1", "--no-plan-input", "--out", dir.file("bare.csv")},
                                dir);
  ASSERT_EQ(bare.status, 0) << bare.out << bare.err;
  EXPECT_NEAR(readCsv(dir.file("bare.csv")).front()[1], 0.0, 1e-9);
}

TEST(PlanInput, StaticPhantomStopPointIsHonoured) {
  TempDir dir("plan_stop");
  riskInto(dir);
  // The AV2 frame has no static PVS; give the hand-over one at s = 40 m.
  writeText(dir.file("out/plan_input.yaml"),
            readText(dir.file("out/plan_input.yaml")) + "stop_route_s_m: 40.0\n");
  const RunResult r = runSrq({"plan", "--route-risk", dir.file("out/route_risk.csv"), "--v0", "1",
                              "--out", dir.file("profile.csv")},
                             dir);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("stop point at s = 40.00 m"), std::string::npos) << r.out;
  for (const auto& row : readCsv(dir.file("profile.csv"))) {
    EXPECT_LE(row[1], 40.0 - 2.0 + 1e-6);  // stop margin 2 m
  }
}

TEST(PlanInput, InfeasibleStopExitsOneAndSaysWhy) {
  TempDir dir("plan_infeasible");
  riskInto(dir);
  const RunResult r = runSrq({"plan", "--route-risk", dir.file("out/route_risk.csv"), "--v0", "1",
                              "--stop-s", "24", "--out", dir.file("profile.csv")},
                             dir);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("status infeasible_start"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("infeasible start: from s0 = 23.05 m at v0 = 1.00 m/s"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("stop point at s = 24"), std::string::npos) << r.err;
}

TEST(PlanInput, MisregisteredPlanInputPlansAStopAndExitsFour) {
  TempDir dir("plan_misreg");
  const RunResult risk =
      runSrq({"risk", "--scenario", av2Scenario(dir, {{"yaw_rad: -0.5664", "yaw_rad: 2.5752"}}),
              "--out", dir.file("out")},
             dir);
  ASSERT_EQ(risk.status, 4) << risk.out << risk.err;
  const RunResult r =
      runSrq({"plan", "--route-risk", dir.file("out/route_risk.csv"), "--v0", "1", "--out",
              dir.file("profile.csv"), "--limits-out", dir.file("limits.csv")},
             dir);
  EXPECT_EQ(r.status, 4) << r.out << r.err;
  for (const auto& row : readCsv(dir.file("limits.csv"))) {
    EXPECT_EQ(row[1], 0.0);
  }
  EXPECT_NEAR(readCsv(dir.file("profile.csv")).back()[2], 0.0, 1e-9);
}

/// The smallest combined limit over [s0, s1] from limits.csv.
double minLimit(const std::string& file, double s0, double s1) {
  double v = 1e9;
  for (const auto& row : readCsv(file)) {
    if (row[0] >= s0 && row[0] <= s1) {
      v = std::min(v, row[1]);
    }
  }
  return v;
}

TEST(PlanInput, EveryMethodGetsMeaningfulLimits) {
  std::array<double, 3> v_min{};
  const std::array<const char*, 3> methods = {"srq", "particles", "set-based"};
  for (int m = 0; m < 3; ++m) {
    TempDir dir(std::string("plan_method_") + methods[m]);
    riskInto(dir, methods[m]);
    EXPECT_NE(readText(dir.file("out/plan_input.yaml")).find(std::string("method: ") + methods[m]),
              std::string::npos);
    const RunResult r = runSrq({"plan", "--route-risk", dir.file("out/route_risk.csv"), "--v0", "1",
                                "--out", dir.file("p.csv"), "--limits-out", dir.file("l.csv")},
                               dir);
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("limit "), std::string::npos) << methods[m] << ": no cluster limits\n"
                                                       << r.out;
    // The occluded oncoming lane crosses the route at s = 35 m.
    v_min[m] = minLimit(dir.file("l.csv"), 34.0, 50.0);
  }
  // Every method limits below the road speed there, and the over-approximating set-based one
  // is never faster than SRQ.
  for (double v : v_min) {
    EXPECT_LT(v, 8.34);
  }
  EXPECT_LE(v_min[2], v_min[0] + 1e-9);
}

}  // namespace
}  // namespace srq

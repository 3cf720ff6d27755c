// Outputs and config hygiene of the srq tool, run as a user would (the real binary SRQ_BINARY):
// `srq process` never mixes a new run with an old one's frames, SIGTERM stops like SIGINT, every
// config section of every file is checked, method names are exact, lane ids can be looked up
// near a point, and OpenCV / OctoMap chatter never reaches the terminal.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "services/run_cli.hpp"
#include "services/test_utils.hpp"

namespace srq {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::readText;
using test::TempDir;
using test::writeText;

const std::string kSample = SRQ_DATA_DIR "/samples/av2_7fab2350";
const std::string kAv2 = SRQ_DATA_DIR "/av2_7fab2350";
const std::string kAv2Map =
    kAv2 + "/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json";
const std::string kSweep0 = kAv2 + "/315966265259836000.bin";

CliResult runSrq(const std::vector<std::string>& args, const TempDir& dir,
                 const std::string& signal_after = "", int sig = SIGINT) {
  return test::runCli(SRQ_BINARY, args, dir, signal_after, sig);
}

std::size_t countLines(const std::string& text) {
  std::size_t n = 0;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) {
    ++n;
  }
  return n;
}

/// A recording of `n` frames: sweep 0 at stamps 10 ms apart inside the poses' span.
void writeRecording(const TempDir& dir, int n) {
  std::string files;
  for (int k = 0; k < n; ++k) {
    files += "    - {file: " + kSweep0 +
             ", stamp_ns: " + std::to_string(315966265259836000LL + 10000000LL * k) + "}\n";
  }
  writeText(dir.file("recording.yaml"),
            "clouds:\n  format: kitti\n  frame: ego\n  files:\n" + files + "poses: {file: " + kAv2 +
                "/sweep_poses_city_SE3_egovehicle.csv}\n"
                "sensor: {file: " +
                kAv2 + "/lidar_calibration_egovehicle_SE3_sensor.csv, name: up_lidar}\n" +
                "lane_map: {file: " + kAv2Map + ", format: av2}\n" +
                "route: [38114426, 38114349, 38114428, 38114332, 38109824]\n");
}

/// The third-party lines that must not reach the user: OpenCV's "[ WARN:0@...]" / "[ INFO...",
/// OctoMap's "Writing N nodes to output stream... done.".
void expectNoChatter(const CliResult& r) {
  for (const std::string& text : {r.out, r.err}) {
    EXPECT_EQ(text.find("[ WARN"), std::string::npos) << text;
    EXPECT_EQ(text.find("[ INFO"), std::string::npos) << text;
    EXPECT_EQ(text.find("nodes to output stream"), std::string::npos) << text;
    EXPECT_EQ(text.find(" done."), std::string::npos) << text;
  }
}

// ---- srq process: the output folder --------------------------------------------------------

// A folder with an older run is refused (nothing touched); --overwrite removes srq's outputs
// (the stale frame folder included) and keeps the user's own files.
TEST(ProcessOutputs, NonEmptyOutIsRefusedUnlessOverwrite) {
  TempDir dir("process_overwrite");
  writeRecording(dir, 1);
  const std::string out = dir.file("out");
  fs::create_directories(out + "/frame_000007");
  writeText(out + "/frame_000007/heatmap.png", "stale");
  writeText(out + "/frames.csv", "stale");
  writeText(out + "/notes.txt", "mine");

  CliResult r = runSrq({"process", "--recording", dir.path().string(), "--out", out}, dir);
  EXPECT_EQ(r.status, 2) << r.err << r.out;
  EXPECT_NE(r.err.find(out + ": output folder is not empty"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pass --overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(readText(out + "/frames.csv"), "stale") << "a refused run must not touch OUT";
  EXPECT_TRUE(fs::exists(out + "/frame_000007/heatmap.png"));

  r = runSrq({"process", "--recording", dir.path().string(), "--out", out, "--overwrite"}, dir);
  EXPECT_EQ(r.status, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("--overwrite: removed 2 outputs of an earlier run"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out + "/frame_000007")) << "stale frame folder left beside the new one";
  EXPECT_TRUE(fs::exists(out + "/frame_000000/heatmap.png"));
  EXPECT_EQ(countLines(readText(out + "/frames.csv")), 2U);  // header + 1 frame
  EXPECT_EQ(readText(out + "/notes.txt"), "mine") << "--overwrite removes only srq's outputs";
  expectNoChatter(r);  // the run wrote fused_map.bt (OctoMap) and PNG/TIFF files (OpenCV)
  EXPECT_TRUE(fs::exists(out + "/fused_map.bt"));

  // An empty existing folder needs no --overwrite.
  fs::create_directories(dir.file("empty"));
  r = runSrq({"process", "--recording", dir.path().string(), "--out", dir.file("empty")}, dir);
  EXPECT_EQ(r.status, 0) << r.err << r.out;
}

// SIGTERM after the first frame stops like SIGINT: the current frame is finished (no frame folder
// without its files), frames.csv / index.html / fused_map.bt are valid, the summary is printed and
// the status is 128 + SIGTERM.
TEST(ProcessOutputs, SigtermStopsLikeSigint) {
  TempDir dir("process_sigterm");
  writeRecording(dir, 12);
  const std::string out = dir.file("out");
  const CliResult r = runSrq({"process", "--recording", dir.path().string(), "--out", out}, dir,
                             "frame 1/12", SIGTERM);
  EXPECT_EQ(r.status, 128 + SIGTERM) << r.err << r.out;
  EXPECT_NE(r.out.find("interrupted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("srq process: outputs in"), std::string::npos) << r.out;
  const std::size_t rows = countLines(readText(out + "/frames.csv"));
  ASSERT_GE(rows, 2U);
  EXPECT_LT(rows, 13U) << "stopped before the end";
  std::size_t folders = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    if (e.is_directory()) {
      ++folders;
      for (const char* f : {"heatmap.png", "visibility.pgm", "visibility.yaml", "risk.tiff"}) {
        EXPECT_TRUE(fs::exists(e.path() / f)) << e.path() << " lacks " << f;
      }
    }
  }
  EXPECT_EQ(folders, rows - 1) << "one complete folder per frames.csv row";
  EXPECT_NE(readText(out + "/index.html").find("</html>"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/fused_map.bt"));
}

// ---- config files: every section of every file --------------------------------------------

TEST(ConfigHygiene, VisibilityRejectsUnknownKeysInEverySection) {
  TempDir dir("visibility_config");
  writeText(dir.file("typo.yaml"), "risk:\n  t_pred: 3.0\n");
  CliResult r = runSrq(
      {"visibility", "--cloud", kSweep0, "--out", dir.file("o"), "--config", dir.file("typo.yaml")},
      dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(dir.file("typo.yaml") + ": unknown key(s): risk.t_pred"), std::string::npos)
      << r.err;

  writeText(dir.file("foo.yaml"), "foo:\n  bar: 1\n");
  r = runSrq(
      {"visibility", "--cloud", kSweep0, "--out", dir.file("o"), "--config", dir.file("foo.yaml")},
      dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(dir.file("foo.yaml") + ": unknown key(s): foo"), std::string::npos) << r.err;

  // The shipped config passes, and the .bt write prints nothing of OctoMap's.
  r = runSrq({"visibility", "--cloud", kSweep0, "--out", dir.file("o"), "--config",
              (SRQ_SOURCE_DIR "/services/config/srq.yaml"), "--bt", dir.file("o/map.bt")},
             dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("o/map.bt")));
  expectNoChatter(r);
}

/// The bundled AV2 scenario with absolute paths and `config:` replaced.
std::string av2Scenario(const std::string& config_path) {
  std::string text = readText(SRQ_SOURCE_DIR "/tests/risk/scenarios/av2_7fab2350.yaml");
  for (std::size_t p = text.find("../../../"); p != std::string::npos; p = text.find("../../../")) {
    text.replace(p, 9, std::string(SRQ_SOURCE_DIR) + "/");
  }
  const std::size_t c = text.find("config: ");
  text.replace(c, text.find('\n', c) - c, "config: " + config_path);
  return text;
}

TEST(ConfigHygiene, ScenarioBaseConfigIsCheckedInEverySection) {
  TempDir dir("scenario_config");
  writeText(dir.file("base.yaml"), "planning:\n  optimiser:\n    v_ref_mps: 10.0\n");
  writeText(dir.file("s.yaml"), av2Scenario(dir.file("base.yaml")));
  const CliResult r =
      runSrq({"risk", "--scenario", dir.file("s.yaml"), "--out", dir.file("o")}, dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(dir.file("base.yaml") + ": unknown key(s): planning.optimiser"),
            std::string::npos)
      << r.err;
}

TEST(ConfigHygiene, MethodNamesAreExact) {
  TempDir dir("method_name");
  for (const char* cmd : {"process", "risk"}) {
    const std::vector<std::string> args =
        std::string(cmd) == "process"
            ? std::vector<std::string>{"process",     "--recording", kSample,   "--out",
                                       dir.file("o"), "--method",    "particle"}
            : std::vector<std::string>{"risk",
                                       "--scenario",
                                       (SRQ_SOURCE_DIR "/tests/risk/scenarios/av2_7fab2350.yaml"),
                                       "--out",
                                       dir.file("o"),
                                       "--method",
                                       "particle"};
    const CliResult r = runSrq(args, dir);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("--method: 'particle' is not one of srq, particles, set-based"),
              std::string::npos)
        << cmd << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir.file("o"))) << "nothing written for a bad method";
}

// ---- srq lanes: finding a route's lane ids ----------------------------------------------------

// The sample's ego pose (sweep_poses_city_SE3_egovehicle.csv, row 1) lies on the route's second
// lane, 38114349 (0.24 m from its centreline), whose only successor is the route's third lane,
// 38114428, the left turn through the intersection (2.8 m away, the next lane listed).
TEST(LanesCli, NearListsTheLanesAroundAPointWithTheirSuccessors) {
  TempDir dir("lanes_near");
  const CliResult r =
      runSrq({"lanes", "--map", kAv2Map, "--near", "5223.81,2385.37", "--radius", "3"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("within 3.00 m of (5223.81, 2385.37), nearest first"), std::string::npos)
      << r.out;
  const std::size_t first = r.out.find("  lane ");
  ASSERT_NE(first, std::string::npos) << r.out;
  const std::string line = r.out.substr(first, r.out.find('\n', first) - first);
  EXPECT_EQ(line.find("  lane 38114349: 0.24 m away"), 0U) << "nearest first: " << r.out;
  EXPECT_NE(line.find("successors: 38114428"), std::string::npos) << line;
  EXPECT_NE(r.out.find("  lane 38114428: 2.77 m away"), std::string::npos) << r.out;

  const CliResult bad = runSrq({"lanes", "--map", kAv2Map, "--near", "5223.81"}, dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--near: expected X,Y"), std::string::npos) << bad.err;
}

TEST(LanesCli, NotASuccessorErrorNamesTheValidSuccessors) {
  TempDir dir("lanes_route");
  const CliResult r = runSrq({"lanes", "--map", kAv2Map, "--route", "38114426,38114428"}, dir);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find("route: lane 38114428 (position 1) is not a successor of lane 38114426; "
                       "its successors: 38114349"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace srq

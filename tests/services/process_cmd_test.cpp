// `srq process` end to end: the real srq binary (SRQ_BINARY) on the bundled Argoverse 2 sample and
// on recordings written by the tests.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "services/run_cli.hpp"
#include "services/test_utils.hpp"
#include "srq/services/heatmap.hpp"

namespace srq {
namespace {

namespace fs = std::filesystem;
using test::readText;
using test::TempDir;
using test::writeText;

const std::string kSample = SRQ_DATA_DIR "/samples/av2_7fab2350";
const std::string kAv2 = SRQ_DATA_DIR "/av2_7fab2350";

using RunResult = test::CliResult;

/// Runs `srq <args>` with stdout/stderr captured in files of `dir`. When `sigint_after` is
/// non-empty, SIGINT is sent once that text appears in stdout+stderr (the frame lines).
RunResult runSrq(const std::vector<std::string>& args, const TempDir& dir,
                 const std::string& sigint_after = "") {
  return test::runCli(SRQ_BINARY, args, dir, sigint_after, SIGINT);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) {
    out.push_back(l);
  }
  return out;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) {
    out.push_back(c);
  }
  if (!line.empty() && line.back() == ',') {
    out.emplace_back();
  }
  return out;
}

/// Width and height from a binary PGM (P5) header (comment lines skipped); checks that the file
/// holds exactly width x height bytes of pixels after the header.
std::pair<int, int> pgmSize(const std::string& path) {
  const std::string data = readText(path);
  std::istringstream in(data);
  std::vector<int> numbers;
  std::string token;
  in >> token;
  EXPECT_EQ(token, "P5") << path;
  while (numbers.size() < 3 && in >> token) {
    if (token[0] == '#') {
      std::getline(in, token);
      continue;
    }
    numbers.push_back(std::stoi(token));
  }
  if (numbers.size() != 3) {
    ADD_FAILURE() << path << ": bad PGM header";
    return {0, 0};
  }
  EXPECT_EQ(numbers[2], 255) << path;
  const auto header_end = static_cast<std::size_t>(in.tellg()) + 1;  // one whitespace byte
  EXPECT_EQ(data.size() - header_end, static_cast<std::size_t>(numbers[0]) * numbers[1]) << path;
  return {numbers[0], numbers[1]};
}

/// The bundled sample processed once (1 worker) for the tests that only read its outputs.
class SampleRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("process_sample");
    out_ = dir_->file("out");
    result_ = new RunResult(runSrq({"process", "--recording", kSample, "--out", out_}, *dir_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static TempDir* dir_;
  static std::string out_;
  static RunResult* result_;
};
TempDir* SampleRun::dir_ = nullptr;
std::string SampleRun::out_;
RunResult* SampleRun::result_ = nullptr;

// The sample has two sweeps (one srq run for all checks: ctest runs every test in its own
// process). Every output exists with the raster's size (100 m at 0.2 m = 500
// cells, srq.yaml defaults).
TEST_F(SampleRun, WritesEveryOutputFramesCsvAndIndexHtml) {
  ASSERT_EQ(result_->status, 0) << result_->err << result_->out;
  EXPECT_NE(result_->out.find("2 of 2 frames processed, 0 failed"), std::string::npos)
      << result_->out;
  for (const char* frame : {"frame_000000", "frame_000001"}) {
    const fs::path d = fs::path(out_) / frame;
    const auto [w, h] = pgmSize((d / "visibility.pgm").string());
    EXPECT_EQ(w, 500);
    EXPECT_EQ(h, 500);
    const std::string yaml = readText((d / "visibility.yaml").string());
    EXPECT_NE(yaml.find("resolution: 0.2"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("image: visibility.pgm"), std::string::npos) << yaml;

    const cv::Mat risk = cv::imread((d / "risk.tiff").string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(risk.empty()) << frame;
    EXPECT_EQ(risk.type(), CV_32FC1);
    EXPECT_EQ(risk.cols, 500);
    EXPECT_EQ(risk.rows, 500);
    double max_risk = 0.0;
    cv::minMaxLoc(risk, nullptr, &max_risk);
    EXPECT_GT(max_risk, 0.0) << "the sample route passes occlusion: some risk expected";

    const cv::Mat png = cv::imread((d / "heatmap.png").string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << frame;
    // The raster at pixels_per_cell, plus the colour bar on the right and the title on top.
    const services::HeatmapOptions look;
    EXPECT_EQ(png.cols, 500 * look.pixels_per_cell + look.colorbar_width_px);
    EXPECT_EQ(png.rows, 500 * look.pixels_per_cell + look.title_height_px);
  }
  const std::string bt = readText((fs::path(out_) / "fused_map.bt").string());
  EXPECT_EQ(bt.rfind("# Octomap OcTree binary file", 0), 0u);
  EXPECT_GT(bt.size(), 10000u);
  // frames.csv has one row per frame; index.html shows the table and the heatmaps in order.
  {
    SCOPED_TRACE("frames.csv");
    const auto rows = lines(readText((fs::path(out_) / "frames.csv").string()));
    ASSERT_EQ(rows.size(), 3u);  // header + 2 frames
    const auto header = cells(rows[0]);
    EXPECT_EQ(header[0], "frame");
    EXPECT_EQ(header[1], "stamp_s");
    for (const char* col : {"points", "nodes", "pvs", "speed_limit_mps", "mapping_ms", "risk_ms",
                            "paint_ms", "limits_ms", "plan_ms", "render_ms"}) {
      EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
    }
    for (std::size_t k = 1; k < rows.size(); ++k) {
      const auto c = cells(rows[k]);
      ASSERT_EQ(c.size(), header.size()) << rows[k];
      EXPECT_EQ(c[0], std::to_string(k - 1));
      EXPECT_EQ(c[2], "ok");
      EXPECT_GT(std::stoul(c[3]), 90000u) << "AV2 sweeps hold ~99k points";
      EXPECT_EQ(c.back(), "ok") << "full 360 deg sweeps are not degenerate";
    }
    EXPECT_EQ(header.back(), "scan");
    // The occlusion memory is off by default: its columns say so and stay empty.
    const auto mem = std::find(header.begin(), header.end(), "memory");
    ASSERT_NE(mem, header.end());
    const auto mem_col = static_cast<std::size_t>(mem - header.begin());
    for (std::size_t k = 1; k < rows.size(); ++k) {
      EXPECT_EQ(cells(rows[k])[mem_col], "off");
      EXPECT_EQ(cells(rows[k])[mem_col + 1], "");
    }
    EXPECT_FALSE(fs::exists(fs::path(out_) / "frame_000000" / "heatmap_memory.png"));
    // The stamps are the sweeps' (ns -> s).
    EXPECT_EQ(cells(rows[1])[1], "315966265.259836");
    EXPECT_EQ(cells(rows[2])[1], "315966265.360032");
  }
  {
    SCOPED_TRACE("index.html");
    const std::string html = readText((fs::path(out_) / "index.html").string());
    const auto a = html.find("frame_000000/heatmap.png");
    const auto b = html.find("frame_000001/heatmap.png");
    ASSERT_NE(a, std::string::npos);
    ASSERT_NE(b, std::string::npos);
    EXPECT_LT(a, b);
    EXPECT_NE(html.find("<table>"), std::string::npos);
    EXPECT_NE(html.find("</html>"), std::string::npos);
  }
}

// Two workers overlap risk/rendering of frame k with mapping of frame k+1; the results must be
// the same as with one worker (mapping stays sequential, assess() is a pure function of it).
TEST_F(SampleRun, TwoWorkersGiveTheSameResults) {
  ASSERT_EQ(result_->status, 0);
  TempDir dir2("process_w2");
  const std::string out2 = dir2.file("out");
  const RunResult r =
      runSrq({"process", "--recording", kSample, "--out", out2, "--workers", "2"}, dir2);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* frame : {"frame_000000", "frame_000001"}) {
    for (const char* file : {"risk.tiff", "visibility.pgm", "heatmap.png"}) {
      EXPECT_EQ(readText((fs::path(out_) / frame / file).string()),
                readText((fs::path(out2) / frame / file).string()))
          << frame << "/" << file;
    }
  }
  // Same rows up to the timing columns.
  const auto r1 = lines(readText((fs::path(out_) / "frames.csv").string()));
  const auto r2 = lines(readText((fs::path(out2) / "frames.csv").string()));
  ASSERT_EQ(r1.size(), r2.size());
  const auto header = cells(r1[0]);
  for (std::size_t k = 1; k < r1.size(); ++k) {
    const auto a = cells(r1[k]);
    const auto b = cells(r2[k]);
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c].size() > 3 && header[c].substr(header[c].size() - 3) == "_ms") {
        continue;
      }
      EXPECT_EQ(a[c], b[c]) << header[c];
    }
  }
}

// `--route auto` finds the manifest's hand-written route from the two sweep poses (the lanes
// risk/route_match_test.cpp checks by hand), so every output is the same as with the manifest's
// route, and stderr says which route was matched.
TEST_F(SampleRun, RouteAutoGivesTheManifestRoutesResults) {
  ASSERT_EQ(result_->status, 0);
  TempDir dir2("process_route_auto");
  const std::string out2 = dir2.file("out");
  const RunResult r =
      runSrq({"process", "--recording", kSample, "--out", out2, "--route", "auto"}, dir2);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("srq process: route auto: [38114426, 38114349, 38114428, 38114332, "
                       "38109824] (5 lanes; the drive from lane 38114349 to 38114349; ahead: lane "
                       "38109824 branches"),
            std::string::npos)
      << r.err;
  for (const char* frame : {"frame_000000", "frame_000001"}) {
    for (const char* file : {"risk.tiff", "visibility.pgm", "heatmap.png"}) {
      EXPECT_EQ(readText((fs::path(out_) / frame / file).string()),
                readText((fs::path(out2) / frame / file).string()))
          << frame << "/" << file;
    }
  }
  const auto r1 = lines(readText((fs::path(out_) / "frames.csv").string()));
  const auto r2 = lines(readText((fs::path(out2) / "frames.csv").string()));
  ASSERT_EQ(r1.size(), r2.size());
  const auto header = cells(r1[0]);
  for (std::size_t k = 1; k < r1.size(); ++k) {
    const auto a = cells(r1[k]);
    const auto b = cells(r2[k]);
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (!header[c].ends_with("_ms")) {
        EXPECT_EQ(a[c], b[c]) << header[c];
      }
    }
  }
}

// --video writes the heatmaps as an MJPG AVI at the recording's rate: read back with OpenCV, it
// has one frame per processed frame, the heatmap's size, ~10 Hz (the sweeps are 0.1002 s apart),
// and frame 1 looks like frame 1's heatmap.png (MJPG is lossy: mean difference only).
TEST_F(SampleRun, VideoHasEveryHeatmapAtTheRecordingsRate) {
  ASSERT_EQ(result_->status, 0);
  TempDir dir2("process_video");
  const std::string out2 = dir2.file("out");
  const std::string avi = dir2.file("heatmaps.avi");
  const RunResult r =
      runSrq({"process", "--recording", kSample, "--out", out2, "--video", avi}, dir2);
  ASSERT_EQ(r.status, 0) << r.err;
  cv::VideoCapture cap(avi, cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_COUNT), 2.0);
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 1.0 / 0.100196, 0.05);
  std::vector<cv::Mat> frames;
  for (cv::Mat f; cap.read(f);) {
    frames.push_back(f.clone());
  }
  ASSERT_EQ(frames.size(), 2U);
  const cv::Mat png =
      cv::imread((fs::path(out_) / "frame_000001" / "heatmap.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(frames[1].size(), png.size());
  cv::Mat diff;
  cv::absdiff(frames[1], png, diff);
  EXPECT_LT(cv::mean(diff)[0], 4.0);
  const std::string html = readText((fs::path(out2) / "index.html").string());
  EXPECT_NE(html.find("<a href=\"../heatmaps.avi\">"), std::string::npos);
}

// A drive the lane graph cannot explain stops the run before any frame, naming the frame and
// stamp: here the poses are moved 200 m east, off every lane of the map.
TEST(ProcessCli, RouteAutoOffTheMapNamesTheFrame) {
  TempDir dir("process_route_gap");
  writeText(dir.file("poses.csv"),
            "timestamp_ns,qw,qx,qy,qz,tx_m,ty_m,tz_m\n"
            "315966265259836000,0.959913855389,-0.00744582713874,-0.0215228021716,"
            "-0.279368428561,5423.81375744,2385.37305919,69.0697341039\n"
            "315966265360032000,0.960756410542,-0.00741647918764,-0.0225619593665,"
            "-0.276374878433,5423.8685546,2385.33568618,69.0706019693\n");
  writeText(dir.file("recording.yaml"),
            "clouds:\n  frame: ego\n  files:\n    - {file: " + kAv2 +
                "/315966265259836000.bin, stamp_ns: 315966265259836000}\n"
                "poses: {file: poses.csv}\n"
                "sensor: {x: 1.35, y: 0, z: 1.64}\n"
                "lane_map: {file: " +
                kAv2 +
                "/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json, "
                "format: av2}\n"
                "route: auto\n");
  const RunResult r =
      runSrq({"process", "--recording", dir.path().string(), "--out", dir.file("o")}, dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("recording.yaml: route auto: frame 0 (stamp 315966265.260 s) at"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("lies on no lane"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("o") + "/frames.csv"));
  // A --route that is neither ids nor auto is refused naming the value.
  const RunResult bad =
      runSrq({"process", "--recording", kSample, "--out", dir.file("o2"), "--route", "12,x3"}, dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--route: 'x3' is not a lane id"), std::string::npos) << bad.err;
}

/// A recording of the two AV2 sweeps with extra frames between them (copies of sweep 0 at
/// intermediate stamps, or a truncated file), all inside the poses' span.
void writeAv2Recording(const TempDir& dir, const std::vector<std::string>& middle_files) {
  std::string files =
      "    - {file: " + kAv2 + "/315966265259836000.bin, stamp_ns: 315966265259836000}\n";
  for (std::size_t k = 0; k < middle_files.size(); ++k) {
    files += "    - {file: " + middle_files[k] +
             ", stamp_ns: " + std::to_string(315966265270000000LL + 10000000LL * k) + "}\n";
  }
  files += "    - {file: " + kAv2 + "/315966265360032000.bin, stamp_ns: 315966265360032000}\n";
  writeText(dir.file("recording.yaml"),
            "clouds:\n  format: kitti\n  frame: ego\n  files:\n" + files + "poses: {file: " + kAv2 +
                "/sweep_poses_city_SE3_egovehicle.csv}\n"
                "sensor: {file: " +
                kAv2 +
                "/lidar_calibration_egovehicle_SE3_sensor.csv, name: "
                "up_lidar}\n"
                "lane_map: {file: " +
                kAv2 +
                "/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede"
                "____PIT_city_47896.json, format: av2}\n"
                "route: [38114426, 38114349, 38114428, 38114332, 38109824]\n");
}

// A truncated sweep in the middle (size not a multiple of 16 bytes) is reported naming the file,
// recorded as failed and skipped; the frames before and after are processed; exit status 1.
// risk.memory.enabled: the first sweep restarts the memory (the memoryless result), the second
// carries it over; frames.csv counts the cleared cells and the tracked PVS / PPZ lines, and each
// frame gets heatmap_memory.png beside heatmap.png.
TEST(ProcessCli, OcclusionMemoryColumnsAndHeatmap) {
  TempDir dir("process_memory");
  writeText(dir.file("memory.yaml"), "risk:\n  memory:\n    enabled: true\n");
  const std::string out = dir.file("out");
  const RunResult r = runSrq({"process", "--quiet", "--recording", kSample, "--config",
                              dir.file("memory.yaml"), "--out", out},
                             dir);
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const auto rows = lines(readText(out + "/frames.csv"));
  ASSERT_EQ(rows.size(), 3u);
  const auto header = cells(rows[0]);
  const auto col = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  const auto f0 = cells(rows[1]);
  const auto f1 = cells(rows[2]);
  EXPECT_EQ(f0[col("memory")], "first-frame");
  EXPECT_EQ(f0[col("vehicle_cells_cleared")], "0");
  EXPECT_EQ(f0[col("pedestrian_cells_cleared")], "0");
  EXPECT_EQ(f1[col("memory")], "carried");
  EXPECT_GT(std::stoul(f1[col("vehicle_cells_cleared")]) +
                std::stoul(f1[col("pedestrian_cells_cleared")]),
            0u);
  EXPECT_GE(std::stoul(f1[col("tracked_ppz_lines")]), 1u);
  EXPECT_EQ(f0[col("tracked_pvs")], f0[col("pvs")]);  // one dynamic PVS, no static one
  for (const char* frame : {"frame_000000", "frame_000001"}) {
    const cv::Mat png =
        cv::imread((fs::path(out) / frame / "heatmap_memory.png").string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(png.empty()) << frame;
  }
}

TEST(ProcessCli, CorruptFrameIsReportedAndSkipped) {
  TempDir dir("process_corrupt");
  const std::string sweep = readText(kAv2 + "/315966265259836000.bin");
  writeText(dir.file("truncated.bin"), sweep.substr(0, 16 * 1000 + 7));
  writeAv2Recording(dir, {dir.file("truncated.bin")});
  const std::string out = dir.file("out");
  const RunResult r = runSrq({"process", "--recording", dir.path().string(), "--out", out}, dir);
  EXPECT_EQ(r.status, 1) << r.err << r.out;
  EXPECT_NE(r.err.find("frame 2/3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated.bin"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("2 of 3 frames processed, 1 failed"), std::string::npos) << r.out;

  const auto rows = lines(readText(out + "/frames.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(cells(rows[1])[2], "ok");
  EXPECT_EQ(cells(rows[2])[2], "failed");
  EXPECT_EQ(cells(rows[3])[2], "ok");
  EXPECT_TRUE(fs::exists(out + "/frame_000000/heatmap.png"));
  EXPECT_FALSE(fs::exists(out + "/frame_000001"));
  EXPECT_TRUE(fs::exists(out + "/frame_000002/heatmap.png"));
  EXPECT_TRUE(fs::exists(out + "/fused_map.bt"));
  const std::string html = readText(out + "/index.html");
  EXPECT_NE(html.find("failed: "), std::string::npos);
  EXPECT_NE(html.find("frame_000002/heatmap.png"), std::string::npos);
}

// SIGINT after the first frame: the current frame finishes, the outputs stay valid (frames.csv
// rows = frames written, index.html complete, fused_map.bt written) and the status is 130.
TEST(ProcessCli, SigintStopsAfterTheCurrentFrame) {
  TempDir dir("process_sigint");
  const std::string sweep0 = kAv2 + "/315966265259836000.bin";
  writeAv2Recording(dir, {sweep0, sweep0, sweep0, sweep0, sweep0, sweep0});
  const std::string out = dir.file("out");
  const RunResult r =
      runSrq({"process", "--recording", dir.path().string(), "--out", out}, dir, "frame 1/8");
  EXPECT_EQ(r.status, 130) << r.err << r.out;
  EXPECT_NE(r.out.find("interrupted"), std::string::npos) << r.out;
  const auto rows = lines(readText(out + "/frames.csv"));
  ASSERT_GE(rows.size(), 2u);
  EXPECT_LT(rows.size(), 9u) << "stopped before the end";
  for (std::size_t k = 1; k < rows.size(); ++k) {
    EXPECT_EQ(cells(rows[k])[2], "ok");
    EXPECT_TRUE(fs::exists(out + "/frame_00000" + std::to_string(k - 1) + "/heatmap.png"));
  }
  const std::string html = readText(out + "/index.html");
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/fused_map.bt"));
}

TEST(ProcessCli, BadArgumentsAndRecordingErrors) {
  TempDir dir("process_args");
  RunResult r =
      runSrq({"process", "--recording", dir.path().string(), "--out", dir.file("o")}, dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no recording manifest"), std::string::npos) << r.err;
  r = runSrq({"process", "--recording", kSample, "--out", dir.file("o"), "--workers", "3"}, dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--workers"), std::string::npos) << r.err;
  writeText(dir.file("bad.yaml"), "risk:\n  t_pred: 3.0\n");
  r = runSrq(
      {"process", "--recording", kSample, "--out", dir.file("o"), "--config", dir.file("bad.yaml")},
      dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("risk.t_pred"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace srq

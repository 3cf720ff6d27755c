// The README's examples and error texts are what the tools print: each documented error text is
// looked up in README.md and produced by running the real srq binary on the mistake it names, and
// the documented `srq risk` example runs as written from the repository root.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string output;  ///< stdout + stderr
};

CliRun runInSourceDir(const std::string& args) {
  const std::string cmd =
      "cd '" + std::string(SRQ_SOURCE_DIR) + "' && '" + SRQ_BINARY + "' " + args + " 2>&1";
  CliRun r;
  std::FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    return r;
  }
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) {
    r.output += buf.data();
  }
  const int w = pclose(pipe);
  r.status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
  return r;
}

std::string readme() {
  std::ifstream in(std::string(SRQ_SOURCE_DIR) + "/README.md");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ReadmeExamples : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("srq_readme_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

const std::string kData = std::string(SRQ_DATA_DIR) + "/av2_7fab2350/";

TEST_F(ReadmeExamples, MisspelledConfigKey) {
  const std::string text = "my.yaml: unknown key(s): risk.t_pred";
  ASSERT_NE(readme().find("`" + text + "`"), std::string::npos);
  const fs::path cfg = write("my.yaml", "risk:\n  t_pred: 3.0\n");
  const CliRun r = runInSourceDir("process --recording data/samples/av2_7fab2350 --out '" +
                                  (dir_ / "out").string() + "' --config '" + cfg.string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(text), std::string::npos) << r.output;
}

TEST_F(ReadmeExamples, UnknownScenarioKey) {
  const std::string text = "s.yaml: unknown key(s): ego.speed";
  ASSERT_NE(readme().find("`" + text + "`"), std::string::npos);
  const fs::path s = write(
      "s.yaml", "version: 1\nlane_map:\n  path: " + kData +
                    "log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json\n"
                    "  format: av2\nroute: [38114426, 38114349]\n"
                    "ego:\n  position_m: [5223.81375744, 2385.37305919]\n  speed: 5.0\n"
                    "visibility:\n  clouds:\n    - path: " +
                    kData + "315966265259836000.bin\n      format: kitti\n");
  const CliRun r = runInSourceDir("risk --scenario '" + s.string() + "' --out '" +
                                  (dir_ / "out").string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(text), std::string::npos) << r.output;
}

TEST_F(ReadmeExamples, MissingCloudInARecording) {
  const std::string text = "recording.yaml: clouds.files[3].file: no such file: ";
  ASSERT_NE(readme().find("`" + text + "...`"), std::string::npos);
  const std::string cloud = kData + "315966265259836000.bin";
  write("recording.yaml",
        "clouds:\n  format: kitti\n  frame: ego\n  files:\n"
        "    - {file: " +
            cloud +
            ", stamp_ns: 315966265259836000}\n"
            "    - {file: " +
            cloud +
            ", stamp_ns: 315966265300000000}\n"
            "    - {file: " +
            cloud +
            ", stamp_ns: 315966265330000000}\n"
            "    - {file: missing.bin, stamp_ns: 315966265360032000}\n"
            "poses:\n  file: " +
            kData +
            "sweep_poses_city_SE3_egovehicle.csv\n"
            "lane_map:\n  file: " +
            kData +
            "log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json\n"
            "  format: av2\nroute: [38114426, 38114349]\n");
  const CliRun r = runInSourceDir("process --recording '" + dir_.string() + "' --out '" +
                                  (dir_ / "out").string() + "'");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(text), std::string::npos) << r.output;
}

TEST_F(ReadmeExamples, RouteAutoOnTheBundledSample) {
  const std::string text =
      "srq process: route auto: [38114426, 38114349, 38114428, 38114332, 38109824] (5 lanes; the "
      "drive from lane 38114349 to 38114349; ahead: lane 38109824 branches (successors 38114712, "
      "38114672): the drive does not say which follows)";
  ASSERT_NE(readme().find("    " + text + "\n"), std::string::npos);
  const CliRun r = runInSourceDir("process --recording data/samples/av2_7fab2350 --quiet --out '" +
                                  (dir_ / "out").string() + "' --route auto");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(text + "\n"), std::string::npos) << r.output;
}

TEST_F(ReadmeExamples, BundledRiskScenarioRunsAsWritten) {
  const std::string cmd = "srq risk --scenario tests/risk/scenarios/av2_7fab2350.yaml --out ";
  ASSERT_NE(readme().find(cmd), std::string::npos);
  const CliRun r = runInSourceDir("risk --scenario tests/risk/scenarios/av2_7fab2350.yaml --out '" +
                                  (dir_ / "av2").string() + "'");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* f :
       {"risk.tiff", "risk.png", "route_risk.csv", "nodes.csv", "pvs.csv", "plan_input.yaml"}) {
    EXPECT_TRUE(fs::exists(dir_ / "av2" / f)) << f;
  }
}

}  // namespace

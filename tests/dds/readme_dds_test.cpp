// The README's "DDS services" commands, pasted as written into a shell: services started in the
// background, srq-replay right after, srq-monitor watching the outputs. Every replayed frame must
// reach rt/speed_profile (and its heatmap the monitor's folder).
//
// The script runs in a scratch folder laid out like the repository (services/, data/ and
// build/release/services/ are links), so the README's relative paths work unchanged. The only
// addition is a Cyclone discovery tag after the README's export line, so parallel runs on the
// same host (default domain, no partition, as documented) never see each other.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "dds/process_utils.hpp"
#include "srq/base/format.hpp"
#include "srq/services/recording.hpp"

namespace srq::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The first ```sh block after the heading `section` of README.md.
std::string readmeBlock(const std::string& section) {
  const std::string readme = readFile(std::string(SRQ_SOURCE_DIR) + "/README.md");
  const std::size_t h = readme.find("\n## " + section + "\n");
  if (h == std::string::npos) {
    return {};
  }
  const std::size_t b = readme.find("```sh\n", h);
  const std::size_t e = readme.find("\n```", b);
  if (b == std::string::npos || e == std::string::npos) {
    return {};
  }
  return readme.substr(b + 6, e - b - 6 + 1);
}

std::string stampText(double stamp_s) { return srq::formatted("%.6f", stamp_s); }

class ReadmeDds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("srq_readme_dds_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "build/release");
    fs::create_symlink(fs::path(SRQ_SOURCE_DIR) / "services", dir_ / "services");
    fs::create_symlink(fs::path(SRQ_SOURCE_DIR) / "data", dir_ / "data");
    fs::create_symlink(fs::path(SRQ_MONITOR_BIN).parent_path(), dir_ / "build/release/services");
  }
  void TearDown() override {
    if (!HasFailure()) {
      fs::remove_all(dir_);
    }
  }
  fs::path dir_;
};

TEST_F(ReadmeDds, PastedCommandsDeliverEveryReplayedFrameToTheSpeedProfile) {
  const std::string block = readmeBlock("DDS services");
  ASSERT_FALSE(block.empty()) << "README.md: no ```sh block under ## DDS services";
  const std::string export_line = "export CYCLONEDDS_URI=";
  const std::size_t ex = block.find(export_line);
  ASSERT_NE(ex, std::string::npos) << block;
  const std::size_t ex_end = block.find('\n', ex) + 1;
  const std::string tag = "srq_readme_" + std::to_string(::getpid());
  // set -e: a failing command (the monitor) ends the script; the trap then stops what the
  // README's last line would have stopped.
  const std::string script = "set -e\ntrap 'kill $(jobs -p) 2>/dev/null || true' EXIT\n" +
                             block.substr(0, ex_end) +
                             "export CYCLONEDDS_URI=\"$CYCLONEDDS_URI,<Discovery><Tag>" + tag +
                             "</Tag></Discovery>\"\n" + block.substr(ex_end);
  {
    std::ofstream out(dir_ / "readme_dds.sh");
    out << script;
  }
  test::ChildProcess shell(
      {"/bin/bash", "-c", "cd '" + dir_.string() + "' && exec /bin/bash readme_dds.sh"},
      (dir_ / "readme_dds.log").string());
  ASSERT_TRUE(shell.waitExit(240s)) << "script still running:\n" << shell.log();
  const std::string log = shell.log();
  EXPECT_EQ(shell.exitStatus(), 0) << script << "\n---\n" << log;

  const services::Recording rec =
      services::loadRecording(std::string(SRQ_DATA_DIR) + "/samples/av2_7fab2350");
  ASSERT_EQ(rec.frames.size(), 2U);
  EXPECT_NE(log.find("srq-replay: published 2 frames"), std::string::npos) << log;
  for (const services::RecordingFrame& f : rec.frames) {
    const std::string stamp = stampText(f.stamp_s);
    SCOPED_TRACE("frame " + stamp);
    EXPECT_NE(log.find("rt/speed_profile           stamp " + stamp), std::string::npos) << log;
    EXPECT_NE(log.find("srq_perception: frame " + stamp), std::string::npos) << log;
    EXPECT_NE(log.find("srq_planner: profile " + stamp), std::string::npos) << log;
    const fs::path png = dir_ / "out/dds" / ("heatmap_" + stamp + ".png");
    EXPECT_TRUE(fs::exists(png)) << png << "\n" << log;
    if (fs::exists(png)) {
      EXPECT_GT(fs::file_size(png), 1000U);
    }
  }
  EXPECT_NE(log.find("srq-monitor: 2 speed profile(s)"), std::string::npos) << log;
}

// Without a perception service, srq-replay does not publish into the void: it waits (bounded)
// and says what is missing.
TEST(ReplayWaits, NoReaderIsAClearErrorAfterTheTimeout) {
  const fs::path dir =
      fs::temp_directory_path() / ("srq_replay_wait_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string uri = std::string("CYCLONEDDS_URI=file://") + SRQ_SOURCE_DIR +
                          "/services/config/cyclonedds-loopback.xml,<Discovery><Tag>srq_wait_" +
                          std::to_string(::getpid()) + "</Tag></Discovery>";
  test::ChildProcess replay(
      {"/usr/bin/env", uri, SRQ_REPLAY_BIN, "--recording",
       std::string(SRQ_DATA_DIR) + "/samples/av2_7fab2350", "--wait-timeout", "1"},
      (dir / "replay.log").string());
  ASSERT_TRUE(replay.waitExit(60s)) << replay.log();
  EXPECT_EQ(replay.exitStatus(), 2) << replay.log();
  EXPECT_NE(replay.log().find("srq-replay: error: no perception service after 1 s: 0 reader(s) "
                              "on rt/points, 0 on rt/ego_state, wanted 1"),
            std::string::npos)
      << replay.log();
  EXPECT_EQ(replay.log().find("published"), std::string::npos) << replay.log();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace srq::dds

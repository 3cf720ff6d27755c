// `srq bag info PATH` (topics, types, counts, start/end, like `ros2 bag info`) and
// `srq bag write --recording DIR --out BAG` (a folder recording as a ROS 2 bag).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "srq/services/bag/bag.hpp"
#include "srq/services/bag/bag_recording.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/recording.hpp"

namespace srq::cli {
namespace {

struct BagArgs {
  std::string path;
  std::string recording;
  std::string out;
  std::string storage = "sqlite3";
  std::string compression = "none";
};

void addBagCommand(CLI::App& app) {
  auto args = std::make_shared<BagArgs>();
  CLI::App* bag = app.add_subcommand("bag", "ROS 2 bags (rosbag2 sqlite3 and MCAP): info, write");
  bag->require_subcommand(1);
  CLI::App* info = bag->add_subcommand(
      "info", "Topics, types, message counts, start, end and duration of a bag");
  info->add_option("path", args->path, "bag folder (metadata.yaml) or a .db3 / .mcap file")
      ->required();
  info->callback([args] {
    const bag::BagReader reader(args->path);
    std::fputs(bag::formatBagInfo(reader.info()).c_str(), stdout);
  });
  CLI::App* write = bag->add_subcommand(
      "write", "Write a folder recording (recording.yaml) as a bag srq process --bag reads");
  write->add_option("--recording", args->recording, "recording directory or manifest")->required();
  write->add_option("--out", args->out, "bag folder to create")->required();
  write->add_option("--storage", args->storage, "sqlite3 or mcap")->default_val("sqlite3");
  write->add_option("--compression", args->compression, "MCAP chunk compression: none, zstd, lz4")
      ->default_val("none");
  write->callback([args] {
    const services::Recording rec = services::loadRecording(args->recording);
    const std::size_t n = bag::writeRecordingBag(rec, args->out, args->storage, args->compression);
    std::printf("srq bag write: %zu frames of %s -> %s (%s)\n", n, rec.name.c_str(),
                args->out.c_str(), args->storage.c_str());
  });
}

const CommandRegistrar kRegisterBag{60, "bag", &addBagCommand};

}  // namespace
}  // namespace srq::cli

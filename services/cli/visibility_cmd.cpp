// `srq visibility`: one point cloud -> OctoMap -> visibility raster, written as map_server PGM +
// YAML and a colour PNG, with a one-line summary.
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/mapping/grid_io.hpp"
#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/config.hpp"
#include "srq/services/heatmap.hpp"

namespace srq::cli {
namespace {

struct VisibilityArgs {
  std::string cloud;
  std::string format;
  std::string cloud_pose;
  std::string sensor_origin;
  std::string config;
  std::string out_dir;
  std::string bt;
};

std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& opt) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size()) {
      throw InvalidArgument(opt + ": '" + part + "' is not a number");
    }
    v.push_back(x);
  }
  if (v.size() != n) {
    throw InvalidArgument(opt + ": expected " + std::to_string(n) +
                          " comma-separated numbers, got '" + text + "'");
  }
  return v;
}

void runVisibility(const VisibilityArgs& a) {
  using Clock = std::chrono::steady_clock;
  mapping::CloudFormat format = mapping::CloudFormat::kKitti;
  if (!a.format.empty()) {
    const auto f = mapping::cloudFormatFromName(a.format);
    if (!f) {
      throw InvalidArgument("--format: '" + a.format + "' is not one of kitti, kitti5, pcd");
    }
    format = *f;
  } else if (std::filesystem::path(a.cloud).extension() == ".pcd") {
    format = mapping::CloudFormat::kPcd;
  }
  srq::Pose3d pose = srq::Pose3d::Identity();
  if (!a.cloud_pose.empty()) {
    const auto p = parseNumbers(a.cloud_pose, 6, "--cloud-pose");
    pose = srq::poseFromXyzRpy(p[0], p[1], p[2], p[3], p[4], p[5]);
  }
  Position3d origin = Position3d::Zero();
  if (!a.sensor_origin.empty()) {
    const auto p = parseNumbers(a.sensor_origin, 3, "--sensor-origin");
    origin = Position3d(p[0], p[1], p[2]);
  }
  mapping::MappingOptions options;
  if (!a.config.empty()) {
    // Only the mapping: section is used here, but the whole file is read and checked, so a typo
    // in any section (or an unknown section) is an error, as in every other tool.
    options = services::loadConfig(a.config).mapping;
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out_dir, ec);
  if (ec) {
    throw IoError(a.out_dir + ": cannot create directory (" + ec.message() + ")");
  }

  const auto t0 = Clock::now();
  mapping::CloudReadStats read_stats;
  const srq::PointCloud cloud = mapping::readCloud(a.cloud, format, &read_stats);
  const double read_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  mapping::MappingPipeline pipeline(options);
  const mapping::MappingFrameResult r = pipeline.processFrame(cloud, pose, origin);

  const std::filesystem::path dir(a.out_dir);
  mapping::writeVisibilityPgm(r.visibility, (dir / "visibility.pgm").string(),
                              (dir / "visibility.yaml").string());
  services::writePng(services::renderVisibility(r.visibility), (dir / "visibility.png").string());
  if (!a.bt.empty()) {
    pipeline.map().writeBt(a.bt);
  }
  std::cout
      << formatted(
             "visibility: points read %zu dropped_nonfinite %zu non_ground %zu | cells "
             "occupied %zu visible %zu occluded %zu | read %.1f ms preprocess %.1f ms octomap "
             "%.1f ms raster %.1f ms total %.1f ms",
             read_stats.points_read, read_stats.points_dropped_nonfinite, r.preprocess.points_out,
             r.cells_occupied, r.cells_visible, r.cells_occluded, read_ms, r.times.preprocess_ms,
             r.times.octomap_ms, r.times.raster_ms, read_ms + r.times.total_ms)
      << "\n";
}

void addVisibilityCommand(CLI::App& app) {
  auto args = std::make_shared<VisibilityArgs>();
  CLI::App* cmd = app.add_subcommand(
      "visibility",
      "Point cloud -> OctoMap -> visibility raster (DIR/visibility.pgm, .yaml, .png)");
  cmd->add_option("--cloud", args->cloud, "point cloud file (KITTI .bin, 5-float .bin, PCD)")
      ->required();
  cmd->add_option("--format", args->format,
                  "kitti | kitti5 | pcd (default: pcd for *.pcd, else kitti)");
  cmd->add_option("--cloud-pose", args->cloud_pose,
                  "x,y,z,roll,pitch,yaw [m, rad]: cloud frame in the map frame (default identity)");
  cmd->add_option("--sensor-origin", args->sensor_origin,
                  "x,y,z [m]: lidar origin in the cloud frame (default 0,0,0)");
  cmd->add_option("--config", args->config, "srq YAML config (its mapping: section is used)");
  cmd->add_option("--out", args->out_dir, "output directory")->required();
  cmd->add_option("--bt", args->bt, "also write the OctoMap as this .bt file (octovis)");
  cmd->callback([args] { runVisibility(*args); });
}

const CommandRegistrar kRegistrar{10, "visibility", &addVisibilityCommand};

}  // namespace
}  // namespace srq::cli

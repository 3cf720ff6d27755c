// `srq process`: offline processing of a recording. Every frame goes through the same
// FramePipeline the DDS perception service uses; per frame a heatmap PNG, the visibility PGM/YAML
// and risk.tiff are written, per recording frames.csv, the fused OctoMap (.bt) and index.html.
//
// Output layout (OUT/):
//   frames.csv            one row per recording frame; status ok, misregistered (not assessed:
//                         ego, route, lanes and cloud do not line up; limit 0 = stop) or failed:
//                         frame, stamp_s, status, points (read), nodes, pvs (dynamic + static),
//                         speed_limit_mps (combined limit at the ego), min_limit_ahead_mps,
//                         ego_speed_mps, plan_v_end_mps, plan_status, max_risk (risk raster),
//                         vehicle_r_c / pedestrian_r_c (largest cluster risk of each class,
//                         docs/risk_units.md), vehicle_limit_mps / pedestrian_limit_mps (lowest
//                         cluster limit of each class, inf without one), then stage
//                         times [ms]: read (cloud file), mapping, risk, paint, limits, plan,
//                         render (heatmap image), write (PNG encode + PGM/YAML + TIFF), total,
//                         the occlusion memory (risk.memory, docs/occlusion_memory.md):
//                         memory ("off", "carried" or the reset that restarted it),
//                         memory_ms, vehicle_cells_cleared / pedestrian_cells_cleared (OCCLUDED
//                         cells no phantom can have reached), tracked_pvs / tracked_ppz_lines
//                         (dynamic PVS and PPZ lines on the memory's rasters; empty when off),
//                         scan ("ok", or "degenerate": too few returns or azimuths with
//                         returns; the rasters are then OCCLUDED but for the sensor's cell)
//   index.html            static page: the table and every heatmap in order
//   fused_map.bt          the OctoMap fused over all mapped frames (octovis opens it)
//   frame_NNNNNN/heatmap.png, visibility.pgm, visibility.yaml, risk.tiff (visibility.*: the
//                         pedestrian raster, mapping::MappingFrameResult::visibility); with the
//                         occlusion memory on also heatmap_memory.png, the same heatmap over the
//                         memory's pedestrian raster (occluded space no phantom can have reached
//                         drawn as visible), to set beside heatmap.png
//
// Robustness: frames.csv is flushed and index.html rewritten (atomically) after every frame, so
// the outputs are valid at any moment; SIGINT or SIGTERM stops after the current frame, writes
// fused_map.bt and the summary and exits 128 + the signal (130, 143). A frame that fails (corrupt
// cloud, ...) is reported, recorded as failed and skipped; the rest are processed and the exit
// status is 1. Any misregistered frame makes the exit status 4 (the run's limits are stops, not
// assessments).
//
// A non-empty OUT is refused (stale frame_* folders of an older run would sit beside the new
// ones) unless --overwrite, which removes srq's own outputs there (the files above) and nothing
// else.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "srq/base/clock.hpp"
#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/mapping/grid_io.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/services/bag/bag_recording.hpp"
#include "srq/services/bag/process_bag_output.hpp"
#include "srq/services/bounded_queue.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/config.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/heatmap.hpp"
#include "srq/services/progress.hpp"
#include "srq/services/recording.hpp"

namespace srq::cli {
namespace {

namespace fs = std::filesystem;
using services::FrameOutput;
using services::FramePipeline;
using services::MappedFrame;
using services::Recording;
using services::RecordingFrame;
using Clock = std::chrono::steady_clock;

// ---- SIGINT / SIGTERM: stop after the current frame -----------------------------------------

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};
extern "C" void onStopSignal(int sig) {
  g_stop_signal.store(sig);
  g_stop.store(true);
  // A second signal ends the process at once.
  std::signal(sig, SIG_DFL);
}

using SignalHandler = void (*)(int);

/// Clears the stop state of an earlier run and installs onStopSignal for `sig`.
/// @returns the previous handler.
SignalHandler installStopHandler(int sig) {
  g_stop.store(false);
  g_stop_signal.store(0);
  return std::signal(sig, onStopSignal);
}

/// Installs onStopSignal for SIGINT and SIGTERM for its lifetime and restores the previous
/// handlers. SIGTERM (kill, timeout(1), a job scheduler) must leave the same valid outputs as
/// Ctrl-C, not a half-written frame folder.
class StopSignalGuard {
 public:
  StopSignalGuard()
      : previous_int_(installStopHandler(SIGINT)), previous_term_(installStopHandler(SIGTERM)) {}
  ~StopSignalGuard() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;
  StopSignalGuard(StopSignalGuard&&) = delete;
  StopSignalGuard& operator=(StopSignalGuard&&) = delete;

 private:
  SignalHandler previous_int_;
  SignalHandler previous_term_;
};

// ---- the output folder ------------------------------------------------------------------------

/// Whether `name` is one of the files or folders `srq process` writes into OUT.
bool isSrqOutput(const fs::directory_entry& e) {
  const std::string name = e.path().filename().string();
  if (e.is_directory()) {
    return name.size() == 12 && name.starts_with("frame_") &&
           name.find_first_not_of("0123456789", 6) == std::string::npos;
  }
  return name == "frames.csv" || name == "index.html" || name == "index.html.tmp" ||
         name == "fused_map.bt";
}

/// Creates OUT, or checks that it is empty; with `overwrite` removes srq's outputs of an earlier
/// run from it first (anything else stays). @throws InvalidArgument for a non-empty OUT without
/// `overwrite`, IoError when OUT cannot be created or cleared.
void prepareOutputDir(const fs::path& out, bool overwrite) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    throw IoError(out.string() + ": cannot create directory (" + ec.message() + ")");
  }
  std::size_t removed = 0;
  std::vector<std::string> others;
  fs::directory_iterator listing(out, ec);
  if (ec) {
    throw IoError(out.string() + ": cannot list directory (" + ec.message() + ")");
  }
  for (const fs::directory_entry& e : listing) {
    if (overwrite && isSrqOutput(e)) {
      fs::remove_all(e.path(), ec);
      if (ec) {
        throw IoError(e.path().string() + ": cannot remove (" + ec.message() + ")");
      }
      ++removed;
    } else {
      others.push_back(e.path().filename().string());
    }
  }
  if (!overwrite && !others.empty()) {
    throw InvalidArgument(out.string() + ": output folder is not empty (" +
                          std::to_string(others.size()) + " entries, e.g. " + others.front() +
                          "); pass --overwrite to replace srq's outputs there, or choose "
                          "another --out");
  }
  if (removed > 0) {
    std::fprintf(stderr,
                 "srq process: --overwrite: removed %zu outputs of an earlier run from %s\n",
                 removed, out.string().c_str());
  }
}

// ---- per-frame records ------------------------------------------------------------------------

struct FrameRecord {
  std::size_t index = 0;
  double stamp_s = 0.0;
  bool ok = false;
  std::string status = "failed";  ///< ok | misregistered | failed
  std::string error;              ///< when !ok: the failure; when misregistered: the reason
  std::string dir;                ///< frame_NNNNNN (relative to OUT)
  std::size_t points = 0;
  std::size_t nodes = 0;
  std::size_t pvs = 0;
  double speed_limit_mps = 0.0;
  double min_limit_ahead_mps = 0.0;
  double ego_speed_mps = 0.0;
  double plan_v_end_mps = 0.0;
  double max_risk = 0.0;
  // Per class (vehicle / pedestrian; docs/risk_units.md): largest cluster risk r_c and lowest
  // cluster limit v_c of the frame (+inf without a limiting cluster).
  double vehicle_r_c = 0.0;
  double pedestrian_r_c = 0.0;
  double vehicle_limit_mps = std::numeric_limits<double>::infinity();
  double pedestrian_limit_mps = std::numeric_limits<double>::infinity();
  std::string plan_status;
  bool scan_degenerate = false;
  services::FrameMemory memory;  ///< enabled, reset and counts (rasters left empty)
  std::size_t tracked_pvs = 0;
  std::size_t tracked_ppz_lines = 0;
  double read_ms = 0.0;
  services::FrameStageTimes times;
  double render_ms = 0.0;
  double write_ms = 0.0;
};

std::string frameDirName(std::size_t index) { return formatted("frame_%06zu", index); }

const char* kCsvHeader =
    "frame,stamp_s,status,points,nodes,pvs,speed_limit_mps,min_limit_ahead_mps,ego_speed_mps,"
    "plan_v_end_mps,plan_status,max_risk,vehicle_r_c,pedestrian_r_c,vehicle_limit_mps,"
    "pedestrian_limit_mps,read_ms,mapping_ms,risk_ms,paint_ms,limits_ms,plan_ms,"
    "render_ms,write_ms,total_ms,memory,memory_ms,vehicle_cells_cleared,pedestrian_cells_cleared,"
    "tracked_pvs,tracked_ppz_lines,scan";

std::string csvRow(const FrameRecord& r) {
  if (!r.ok) {
    return formatted("%zu,%.6f,failed,,,,,,,,,,,,,,%.3f,,,,,,,,,,,,,,,", r.index, r.stamp_s,
                     r.read_ms);
  }
  const double total = r.read_ms + r.times.total() + r.render_ms + r.write_ms;
  // The occlusion memory's columns (empty but its state when off).
  std::string memory = "off,,,,,";
  if (r.memory.enabled) {
    const std::string_view reset = r.memory.reset == risk::MemoryReset::kNone
                                       ? std::string_view("carried")
                                       : risk::toString(r.memory.reset);
    memory = std::string(reset) + "," + formatted("%.3f", r.times.memory_ms) + "," +
             std::to_string(r.memory.vehicle_cells_cleared) + "," +
             std::to_string(r.memory.pedestrian_cells_cleared) + "," +
             std::to_string(r.tracked_pvs) + "," + std::to_string(r.tracked_ppz_lines);
  }
  return formatted(
      "%zu,%.6f,%s,%zu,%zu,%zu,%.4f,%.4f,%.4f,%.4f,%s,%.6g,%.6g,%.6g,%.4f,%.4f,%.3f,%.3f,"
      "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%s,%s",
      r.index, r.stamp_s, r.status.c_str(), r.points, r.nodes, r.pvs, r.speed_limit_mps,
      r.min_limit_ahead_mps, r.ego_speed_mps, r.plan_v_end_mps, r.plan_status.c_str(), r.max_risk,
      r.vehicle_r_c, r.pedestrian_r_c, r.vehicle_limit_mps, r.pedestrian_limit_mps, r.read_ms,
      r.times.mapping_ms, r.times.risk_ms, r.times.paint_ms, r.times.limits_ms, r.times.plan_ms,
      r.render_ms, r.write_ms, total, memory.c_str(), r.scan_degenerate ? "degenerate" : "ok");
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// The static index page: a summary, the table of frames.csv and the heatmaps in order.
std::string indexHtml(const Recording& rec, const std::vector<FrameRecord>& records,
                      std::size_t total_frames, bool finished, const std::string& video_href) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>srq process: "
    << htmlEscape(rec.name) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:1.5em;background:#fafafa;color:#222}\n"
    << "table{border-collapse:collapse;font-size:0.85em}\n"
    << "th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}\n"
    << "th{background:#eee}\ntr.failed td{background:#fdd}\n"
    << "figure{display:inline-block;margin:0.5em}\nfigure img{max-width:100%;"
       "border:1px solid #999}\n"
    << "</style>\n</head>\n<body>\n<h1>srq process: " << htmlEscape(rec.name) << "</h1>\n"
    << "<p>Recording <code>" << htmlEscape(rec.manifest_file) << "</code>: " << records.size()
    << " of " << total_frames << " frames " << (finished ? "processed" : "processed so far")
    << ". Table: <a href=\"frames.csv\">frames.csv</a>; fused OctoMap: "
       "<a href=\"fused_map.bt\">fused_map.bt</a> (octovis)."
    << (video_href.empty() ? std::string()
                           : " Heatmap video (MJPG AVI): <a href=\"" + htmlEscape(video_href) +
                                 "\">" + htmlEscape(video_href) + "</a>.")
    << "</p>\n";
  h << "<table>\n<tr><th>frame</th><th>stamp [s]</th><th>status</th><th>points</th>"
       "<th>nodes</th><th>PVS</th><th>limit at ego [m/s]</th><th>min limit ahead [m/s]</th>"
       "<th>ego speed [m/s]</th><th>max risk</th><th>mapping [ms]</th><th>risk [ms]</th>"
       "<th>paint [ms]</th><th>limits [ms]</th><th>plan [ms]</th><th>render [ms]</th></tr>\n";
  for (const auto& r : records) {
    if (!r.ok) {
      h << "<tr class=\"failed\"><td>" << r.index << "</td><td>" << formatted("%.3f", r.stamp_s)
        << R"(</td><td colspan="14" style="text-align:left">failed: )" << htmlEscape(r.error)
        << "</td></tr>\n";
      continue;
    }
    h << "<tr><td><a href=\"#f" << r.index << "\">" << r.index << "</a></td><td>"
      << formatted("%.3f", r.stamp_s) << "</td><td>" << htmlEscape(r.status) << "</td><td>"
      << r.points << "</td><td>" << r.nodes << "</td><td>" << r.pvs << "</td><td>"
      << formatted("%.2f", r.speed_limit_mps) << "</td><td>"
      << formatted("%.2f", r.min_limit_ahead_mps) << "</td><td>"
      << formatted("%.2f", r.ego_speed_mps) << "</td><td>" << formatted("%.3g", r.max_risk)
      << "</td><td>" << formatted("%.1f", r.times.mapping_ms) << "</td><td>"
      << formatted("%.2f", r.times.risk_ms) << "</td><td>" << formatted("%.2f", r.times.paint_ms)
      << "</td><td>" << formatted("%.2f", r.times.limits_ms) << "</td><td>"
      << formatted("%.2f", r.times.plan_ms) << "</td><td>" << formatted("%.1f", r.render_ms)
      << "</td></tr>\n";
  }
  h << "</table>\n";
  for (const auto& r : records) {
    if (!r.ok) {
      continue;
    }
    h << "<figure id=\"f" << r.index << "\"><img src=\"" << r.dir << "/heatmap.png\" alt=\"frame "
      << r.index << " heatmap\"><figcaption>frame " << r.index << ", stamp "
      << formatted("%.3f", r.stamp_s) << " s: <a href=\"" << r.dir
      << "/risk.tiff\">risk.tiff</a>, <a href=\"" << r.dir
      << "/visibility.pgm\">visibility.pgm</a></figcaption></figure>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

/// Writes `text` to a temporary file beside `path` and renames it over `path` (never half-written).
void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) {
      throw IoError(tmp.string() + ": cannot write");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    throw IoError(path.string() + ": cannot replace (" + ec.message() + ")");
  }
}

// ---- the two stages ---------------------------------------------------------------------------

/// Stage 1 result: a mapped frame, or the error that stopped it.
struct Stage1Item {
  std::size_t index = 0;
  double read_ms = 0.0;
  std::optional<MappedFrame> mapped;
  std::string error;
};

Stage1Item readAndMap(const Recording& rec, std::size_t k, FramePipeline& pipeline) {
  const RecordingFrame& f = rec.frames[k];
  Stage1Item item;
  item.index = k;
  try {
    const auto t0 = Clock::now();
    services::FrameInput in;
    in.cloud = f.loadCloud();
    item.read_ms = msSince(t0);
    in.cloud_pose_map = rec.cloudPoseMap(f);
    in.sensor_origin_cloud = rec.sensorOriginCloud();
    in.ego = rec.egoState(f);
    in.stamp_s = f.stamp_s;
    item.mapped = pipeline.map(in);
  } catch (const std::exception& e) {
    // srq::Error names its input; anything else (a third-party reader, bad_alloc) still only
    // fails this frame.
    item.error = e.what();
  }
  return item;
}

struct ProcessArgs {
  std::string recording;
  std::string out_dir;
  std::string config;
  std::string method = "srq";
  int workers = 1;
  bool quiet = false;
  bag::BagInputOptions bag;         ///< --bag and its options (bag.bag empty: --recording)
  std::string route;                ///< --route ID,ID,...
  std::vector<double> sensor_pose;  ///< --sensor-pose x,y,z,roll,pitch,yaw
  std::vector<double> origin;       ///< --lane-map-origin lat,lon
  std::string bag_out;
  std::string bag_out_storage = "sqlite3";
  std::string video;  ///< --video FILE.avi
  bool overwrite = false;
};

/// The recording: a folder manifest (--recording) or a ROS 2 bag (--bag with its options).
Recording loadInput(const ProcessArgs& a) {
  if (a.bag.bag.empty() == a.recording.empty()) {
    throw InvalidArgument("srq process: give exactly one of --recording and --bag");
  }
  const bool route_auto = a.route == "auto";
  std::vector<LaneId> route;
  if (!route_auto) {
    std::stringstream ss(a.route);
    std::string id;
    while (std::getline(ss, id, ',')) {
      try {
        std::size_t used = 0;
        route.push_back(std::stoll(id, &used));
        if (used != id.size()) {
          throw InvalidArgument(id);
        }
      } catch (const std::exception&) {
        throw InvalidArgument("--route: '" + id + "' is not a lane id (give ID,ID,... or auto)");
      }
    }
  }
  if (a.bag.bag.empty()) {
    Recording rec = services::loadRecording(a.recording);
    if (route_auto || !route.empty()) {  // --route overrides the manifest's route
      rec.route_auto = route_auto;
      rec.route = route;
    }
    return rec;
  }
  bag::BagInputOptions o = a.bag;
  o.route = route;
  o.route_auto = route_auto;
  if (!a.sensor_pose.empty()) {
    const auto& p = a.sensor_pose;
    o.sensor_pose_ego = srq::poseFromXyzRpy(p[0], p[1], p[2], p[3], p[4], p[5]);
  }
  if (!a.origin.empty()) {
    o.origin_lat_deg = a.origin[0];
    o.origin_lon_deg = a.origin[1];
  }
  return bag::loadBagRecording(o);
}

/// Speed-limit markers for the heatmap (route s [m], limit [m/s]): the combined limit at the ego,
/// and for every risk cluster with a limit, where that limit starts to apply and at its
/// risk-weighted position p_c (paper IV-E), when they lie ahead of the ego on the route.
std::vector<std::pair<double, double>> speedLimitMarkers(const FrameOutput& o) {
  std::vector<std::pair<double, double>> markers;
  markers.emplace_back(o.ego_route_s_m, o.speed_limit_mps);
  for (const auto& c : o.limits.clusters) {
    if (!c.hasLimit()) {
      continue;
    }
    for (const double s : {c.apply_begin_m, c.weighted_s_m}) {
      if (s > o.ego_route_s_m + 2.0) {
        markers.emplace_back(s, o.limits.vLimitAt(s));
      }
    }
  }
  return markers;
}

/// Stage 2 of one frame: risk, limits, plan, rendering and the per-frame files.
FrameRecord assessAndWrite(const Recording& rec, const FramePipeline& pipeline, const fs::path& out,
                           Stage1Item item, bag::ProcessBagOutput* bag_out,
                           services::HeatmapVideo* video) {
  FrameRecord r;
  r.index = item.index;
  r.stamp_s = rec.frames[item.index].stamp_s;
  r.read_ms = item.read_ms;
  r.dir = frameDirName(item.index);
  if (!item.mapped) {
    r.error = item.error;
    return r;
  }
  try {
    const FrameOutput o = pipeline.assess(std::move(*item.mapped));
    r.status = o.status();
    r.error = o.registration.reason;
    r.times = o.times;
    r.points = o.counts.points_in;
    r.nodes = o.counts.nodes;
    r.pvs = o.counts.pvsCount(o.risk.static_pvs.has_value());
    r.speed_limit_mps = o.speed_limit_mps;
    r.min_limit_ahead_mps = o.min_limit_ahead_mps;
    r.ego_speed_mps = o.ego.speed_mps;
    r.plan_v_end_mps = o.profile.v_mps.empty() ? 0.0 : o.profile.v_mps.back();
    r.plan_status = planning::toString(o.profile.summary.status);
    r.scan_degenerate = o.scan_degenerate;
    r.memory.enabled = o.memory.enabled;
    r.memory.reset = o.memory.reset;
    r.memory.vehicle_cells_cleared = o.memory.vehicle_cells_cleared;
    r.memory.pedestrian_cells_cleared = o.memory.pedestrian_cells_cleared;
    r.tracked_pvs = o.memory.enabled ? o.risk.dynamic_pvs.size() : 0;
    r.tracked_ppz_lines = o.memory.enabled ? o.risk.ppz.lines.size() : 0;
    for (float v : o.risk_map.values) {
      r.max_risk = std::max(r.max_risk, static_cast<double>(v));
    }
    for (const planning::RiskCluster& c : o.limits.clusters) {
      const bool veh = c.risk_class == planning::RiskClass::kVehicle;
      double& rc = veh ? r.vehicle_r_c : r.pedestrian_r_c;
      double& vl = veh ? r.vehicle_limit_mps : r.pedestrian_limit_mps;
      rc = std::max(rc, c.total_risk);
      vl = std::min(vl, c.v_limit_mps);
    }

    const fs::path dir = out / r.dir;
    fs::create_directories(dir);
    auto t0 = Clock::now();
    services::HeatmapOverlay overlay;
    overlay.speed_limits = speedLimitMarkers(o);
    overlay.title =
        o.misregistered()
            ? formatted("%s  frame %zu  t = %.3f s  |  MISREGISTERED: stop", rec.name.c_str(),
                        r.index, r.stamp_s)
            : formatted("%s  frame %zu  t = %.3f s  |  limit %.1f m/s, min ahead %.1f m/s",
                        rec.name.c_str(), r.index, r.stamp_s, r.speed_limit_mps,
                        r.min_limit_ahead_mps);
    const services::RgbImage image =
        services::renderHeatmap(o.visibility, o.risk_map, o.risk, pipeline.laneMap(),
                                pipeline.route(), o.ego, overlay, services::HeatmapOptions{});
    r.render_ms = msSince(t0);
    t0 = Clock::now();
    services::writePng(image, (dir / "heatmap.png").string());
    if (o.memory.enabled && !o.memory.pedestrian.cells.empty()) {
      services::writePng(
          services::renderHeatmap(o.memory.pedestrian, o.risk_map, o.risk, pipeline.laneMap(),
                                  pipeline.route(), o.ego, overlay, services::HeatmapOptions{}),
          (dir / "heatmap_memory.png").string());
    }
    mapping::writeVisibilityPgm(o.visibility, (dir / "visibility.pgm").string(),
                                (dir / "visibility.yaml").string());
    services::writeRiskTiff(o.risk_map, (dir / "risk.tiff").string());
    if (bag_out != nullptr) {
      bag_out->writeFrame(rec, rec.frames[item.index], o, image);
    }
    if (video != nullptr) {
      video->write(image);
    }
    r.write_ms = msSince(t0);
    r.ok = true;
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

/// [1/s] the video's playback rate: the recording's frame rate (frames over the stamps' span),
/// 10 Hz for a single frame, clamped to [1, 100] Hz so players accept it.
double videoRateHz(const Recording& rec) {
  const std::size_t n = rec.frames.size();
  if (n < 2) {
    return 10.0;
  }
  const double span_s = rec.frames.back().stamp_s - rec.frames.front().stamp_s;
  const double rate = span_s > 0.0 ? static_cast<double>(n - 1) / span_s : 10.0;
  return std::clamp(rate, 1.0, 100.0);
}

/// The recording and its lane map, the route resolved when it is `auto` (and said on stderr).
std::pair<Recording, LaneMap> loadScene(const ProcessArgs& a) {
  Recording rec = loadInput(a);
  LaneMap lanes = services::loadSceneLaneMap(rec.lane_map);
  if (rec.route_auto) {
    const RouteMatch m = services::resolveAutoRoute(rec, lanes);
    std::string ids;
    for (const LaneId id : rec.route) {
      ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    }
    std::fprintf(
        stderr, "srq process: route auto: [%s] (%zu lanes; the drive from lane %lld to %lld%s%s)\n",
        ids.c_str(), rec.route.size(), static_cast<long long>(rec.route[m.first_driven]),
        static_cast<long long>(rec.route[m.last_driven]),
        m.ahead_note.empty() ? "" : "; ahead: ", m.ahead_note.c_str());
  }
  return {std::move(rec), std::move(lanes)};
}

/// Everything a run writes besides the frame folders: OUT itself, frames.csv, and the optional
/// bag and video.
struct ProcessOutputs {
  fs::path out;
  std::unique_ptr<bag::ProcessBagOutput> bag_out;
  std::unique_ptr<services::HeatmapVideo> video;
  std::string video_href;  ///< as index.html links the video: relative to OUT
  std::ofstream csv;

  ProcessOutputs(const ProcessArgs& a, const Recording& rec) : out(a.out_dir) {
    prepareOutputDir(out, a.overwrite);
    if (!a.bag_out.empty()) {
      bag_out = std::make_unique<bag::ProcessBagOutput>(a.bag_out, a.bag_out_storage, rec);
    }
    if (!a.video.empty()) {
      video = std::make_unique<services::HeatmapVideo>(a.video, videoRateHz(rec));
      video_href = fs::absolute(a.video).lexically_relative(fs::absolute(out)).string();
    }
    csv.open(out / "frames.csv", std::ios::binary | std::ios::trunc);
    if (!csv) {
      throw IoError((out / "frames.csv").string() + ": cannot write");
    }
    csv << kCsvHeader << "\n" << std::flush;
  }
};

/// The frames done so far: their records, the counters, the progress line; every finished frame
/// goes to frames.csv and index.html at once, so an interrupted run leaves consistent outputs.
class FrameLog {
 public:
  FrameLog(const ProcessArgs& a, const Recording& rec, ProcessOutputs& outputs)
      : a_(a),
        rec_(rec),
        outputs_(outputs),
        n_(rec.frames.size()),
        progress_(n_, std::cerr, !a.quiet && services::Progress::isTerminal(STDERR_FILENO)) {}

  void finish(FrameRecord r) {
    std::string line;
    if (r.ok) {
      line = formatted(
          "frame %zu/%zu stamp %.3f s: %zu points, %zu nodes, %zu PVS, limit %.2f m/s (%.0f ms)",
          r.index + 1, n_, r.stamp_s, r.points, r.nodes, r.pvs, r.speed_limit_mps,
          r.read_ms + r.times.total() + r.render_ms + r.write_ms);
      if (r.status == "misregistered") {
        ++misregistered_;
        line =
            formatted("frame %zu/%zu stamp %.3f s: MISREGISTERED, not assessed, limit 0 (stop): ",
                      r.index + 1, n_, r.stamp_s);
        progress_.message("srq process: " + line + r.error);
      }
    } else {
      ++failed_;
      line = formatted("frame %zu/%zu stamp %.3f s: FAILED, skipped: ", r.index + 1, n_, r.stamp_s);
      progress_.message("srq process: " + line + r.error);
    }
    outputs_.csv << csvRow(r) << "\n" << std::flush;
    records_.push_back(std::move(r));
    writeAtomically(outputs_.out / "index.html",
                    indexHtml(rec_, records_, n_, false, outputs_.video_href));
    if (!a_.quiet) {
      progress_.update(records_.size(), line);
    }
  }

  void close() { progress_.finish(); }
  const std::vector<FrameRecord>& records() const { return records_; }
  std::size_t failed() const { return failed_; }
  std::size_t misregistered() const { return misregistered_; }

 private:
  const ProcessArgs& a_;
  const Recording& rec_;
  ProcessOutputs& outputs_;
  std::size_t n_;
  services::Progress progress_;
  std::vector<FrameRecord> records_;
  std::size_t failed_ = 0;
  std::size_t misregistered_ = 0;
};

/// Two-stage pipeline: mapping (sequential, it fuses) on a worker thread, risk + rendering of
/// frame k here while frame k+1 is mapped. Capacity 1: at most one mapped frame waits, so memory
/// stays bounded and Ctrl-C stops at most one frame later than with one worker.
void runTwoStage(const Recording& rec, FramePipeline& pipeline, ProcessOutputs& outputs,
                 FrameLog& log) {
  const std::size_t n = rec.frames.size();
  services::BoundedQueue<Stage1Item> queue(1);
  std::exception_ptr mapper_error;
  std::thread mapper([&] {
    try {
      for (std::size_t k = 0; k < n && !g_stop.load(); ++k) {
        if (!queue.push(readAndMap(rec, k, pipeline))) {
          break;
        }
      }
    } catch (...) {
      mapper_error = std::current_exception();
    }
    queue.producerDone();
  });
  try {
    while (auto item = queue.pop()) {
      log.finish(assessAndWrite(rec, pipeline, outputs.out, std::move(*item), outputs.bag_out.get(),
                                outputs.video.get()));
      if (g_stop.load()) {
        break;
      }
    }
  } catch (...) {
    queue.close();
    mapper.join();
    throw;
  }
  queue.close();
  mapper.join();
  if (mapper_error) {
    std::rethrow_exception(mapper_error);
  }
}

/// The summary lines on stdout, then the exit status: 128 + signal when interrupted, 4 when a
/// frame was misregistered, 1 when one failed.
void reportRun(const ProcessArgs& a, const FrameLog& log, std::size_t n, const fs::path& out,
               double wall_s) {
  const std::size_t failed = log.failed();
  const std::size_t misregistered = log.misregistered();
  const std::size_t done = log.records().size();
  const bool interrupted = g_stop.load();
  std::printf(
      "srq process: %zu of %zu frames processed, %zu failed, %zu misregistered, %.2f s wall "
      "(%.2f frames/s, %d worker%s)%s\n",
      done - failed, n, failed, misregistered, wall_s,
      wall_s > 0 ? static_cast<double>(done) / wall_s : 0.0, a.workers, a.workers == 1 ? "" : "s",
      interrupted ? ", interrupted" : "");
  std::printf("srq process: outputs in %s (index.html, frames.csv, fused_map.bt, frame_*/)\n",
              out.string().c_str());
  std::fflush(stdout);
  if (interrupted) {
    throw ExitStatus{128 + g_stop_signal.load()};
  }
  if (misregistered > 0) {
    std::fprintf(stderr,
                 "srq process: %zu frame(s) misregistered: the ego, route, lane map and cloud do "
                 "not line up (see the status column of frames.csv); their limit is a stop\n",
                 misregistered);
    throw ExitStatus{4};
  }
  if (failed > 0) {
    throw ExitStatus{1};
  }
}

void runProcess(const ProcessArgs& a) {
  if (a.workers != 1 && a.workers != 2) {
    throw InvalidArgument("--workers: must be 1 or 2, not " + std::to_string(a.workers));
  }
  const auto method = risk::parseRiskMethod(a.method);
  if (!method) {
    throw InvalidArgument("--method: '" + a.method + "' is not one of srq, particles, set-based");
  }
  const services::SrqConfig cfg =
      a.config.empty() ? services::defaultConfig() : services::loadConfig(a.config);
  auto [rec, lanes] = loadScene(a);
  FramePipeline pipeline(cfg, std::move(lanes), rec.route, *method);
  ProcessOutputs outputs(a, rec);

  const std::size_t n = rec.frames.size();
  FrameLog log(a, rec, outputs);
  StopSignalGuard stop_signals;
  const auto t_start = Clock::now();
  if (a.workers == 1) {
    for (std::size_t k = 0; k < n && !g_stop.load(); ++k) {
      log.finish(assessAndWrite(rec, pipeline, outputs.out, readAndMap(rec, k, pipeline),
                                outputs.bag_out.get(), outputs.video.get()));
    }
  } else {
    runTwoStage(rec, pipeline, outputs, log);
  }
  log.close();

  if (outputs.video) {
    outputs.video->close();
  }
  if (outputs.bag_out) {
    outputs.bag_out->close();
  }
  pipeline.writeFusedMap((outputs.out / "fused_map.bt").string());
  writeAtomically(outputs.out / "index.html",
                  indexHtml(rec, log.records(), n, true, outputs.video_href));
  const double wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  reportRun(a, log, n, outputs.out, wall_s);
}

void addProcessCommand(CLI::App& app) {
  auto args = std::make_shared<ProcessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "process",
      "Run mapping, risk and planning over every frame of a recording and write heatmaps, "
      "visibility rasters, risk rasters, frames.csv, the fused OctoMap and index.html");
  cmd->add_option("--recording", args->recording,
                  "recording directory (with recording.yaml) or manifest file");
  cmd->add_option("--bag", args->bag.bag,
                  "ROS 2 bag (folder with metadata.yaml, or .db3 / .mcap) instead of --recording");
  cmd->add_option("--bag-manifest", args->bag.manifest,
                  "bag manifest YAML (default: BAG/srq_bag.yaml when present)");
  cmd->add_option("--cloud-topic", args->bag.cloud_topic,
                  "PointCloud2 topic (default: the bag's one PointCloud2 topic)");
  cmd->add_option("--pose-topic", args->bag.pose_topic,
                  "ego pose topic: nav_msgs/msg/Odometry or tf2_msgs/msg/TFMessage (map -> "
                  "base_link); default: the one Odometry topic, else /tf");
  cmd->add_option("--clouds-frame", args->bag.clouds_frame,
                  "ego | sensor: the frame the bag's points are in (default: from frame_id)");
  cmd->add_option("--lane-map", args->bag.lane_map_file, "lane map file (with --bag)");
  cmd->add_option("--lane-map-format", args->bag.lane_map_format,
                  "yaml | lanelet2 | av2 (default: from the extension)");
  cmd->add_option("--lane-map-origin", args->origin, "lanelet2 projection origin lat,lon [deg]")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--route", args->route,
                  "route lane ids, comma-separated, or auto (the lanes the ego poses follow); "
                  "overrides the manifest's route");
  cmd->add_option("--sensor-pose", args->sensor_pose,
                  "lidar mounting T_ego_sensor x,y,z,roll,pitch,yaw [m, rad] (with --bag)")
      ->delimiter(',')
      ->expected(6);
  cmd->add_option("--bag-out", args->bag_out,
                  "also write the outputs as a ROS 2 bag (new folder; ros2 bag play, Foxglove)");
  cmd->add_option("--video", args->video,
                  "also write the heatmaps as an MJPG .avi video at the recording's frame rate "
                  "(failed frames are left out)");
  cmd->add_option("--bag-out-storage", args->bag_out_storage, "sqlite3 or mcap")
      ->default_val("sqlite3");
  cmd->add_option("--out", args->out_dir,
                  "output directory (created; must be empty unless --overwrite)")
      ->required();
  cmd->add_flag("--overwrite", args->overwrite,
                "replace the outputs of an earlier srq process run in --out (frame_* folders, "
                "frames.csv, index.html, fused_map.bt; other files stay)");
  cmd->add_option("--config", args->config, "srq YAML config (default: built-in defaults)");
  cmd->add_option("--workers", args->workers,
                  "1: sequential; 2: risk + rendering of frame k overlap mapping of frame k+1")
      ->default_val(1);
  cmd->add_option("--method", args->method, "risk method: srq, particles, set-based")
      ->default_val("srq");
  cmd->add_flag("--quiet", args->quiet, "no progress output (errors and the summary only)");
  cmd->callback([args] { runProcess(*args); });
}

const CommandRegistrar kRegisterProcess{50, "process", &addProcessCommand};

}  // namespace
}  // namespace srq::cli

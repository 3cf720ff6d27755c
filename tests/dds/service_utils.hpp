#pragma once
// Shared pieces of the service tests: the service config file of a test, and a subscriber that
// collects the services' outputs.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "dds/process_utils.hpp"
#include "dds/test_utils.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/perception_node.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/dds/writer.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/recording.hpp"

namespace srq::dds::test {

inline const std::string kAv2Recording =
    std::string(SRQ_DATA_DIR) + "/samples/av2_7fab2350/recording.yaml";
inline const std::string kSrqYaml = std::string(SRQ_SOURCE_DIR) + "/services/config/srq.yaml";

/// A fresh directory for one test's files (configs, logs).
inline std::string makeTestDir(const std::string& tag) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("srq_dds_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// Writes a service config for the AV2 sample scene on `domain`/`partition`;
/// `extra_dds`: more lines of the dds: section ("  key: value\n"). Sensors are read reliable
/// unless `extra_dds` says otherwise: these tests count every frame, and a best-effort reader
/// loses a whole ~1 MB cloud to one dropped datagram when a slow (sanitized, loaded) build lets
/// the socket buffer overflow.
inline std::string writeServiceConfig(const std::string& dir, std::uint32_t domain,
                                      const std::string& partition,
                                      const std::string& extra_dds = "") {
  const std::string path = dir + "/service.yaml";
  std::ofstream out(path);
  out << "srq_config: " << kSrqYaml << "\n"
      << "dds:\n"
      << "  domain_id: " << domain << "\n"
      << "  partition: " << partition << "\n"
      << "  ego_wait_s: 5.0\n"
      << "  status_period_s: 0.5\n";
  if (extra_dds.find("sensor_reliability:") == std::string::npos) {
    out << "  sensor_reliability: reliable\n";
  }
  out << extra_dds << "scene:\n"
      << "  recording: " << kAv2Recording << "\n";
  return path;
}

struct ReceivedImage {
  double stamp_s = 0.0;
  ImageMessage image;  // a copy (owning)
};
struct ReceivedGrid {
  double stamp_s = 0.0;
  GridGeometry geometry;
  VisibilityGrid grid;
  float resolution = 0.0F;
};
struct ReceivedProfile {
  double stamp_s = 0.0;
  planning::SpeedProfile profile;
};
struct ReceivedStatus {
  double stamp_s = 0.0;
  std::string node;
  std::uint64_t received = 0, rejected = 0, published = 0, failed = 0;
  std::string last_rejection;
  std::uint64_t misregistered = 0;
  std::string last_misregistration;
  std::uint64_t degenerate = 0, input_gaps = 0, stalls = 0;
  bool stale = false;
  double input_age_s = -1.0;
  std::string last_fault;
};

inline ImageMessage copyImage(const msg::Image& m) {
  ImageMessage c;
  c.header = {toSeconds(m.header.stamp), m.header.frame_id ? m.header.frame_id : ""};
  c.height = m.height;
  c.width = m.width;
  c.encoding = m.encoding ? m.encoding : "";
  c.is_bigendian = m.is_bigendian != 0;
  c.step = m.step;
  c.data.assign(m.data._buffer, m.data._buffer + m.data._length);
  return c;
}

/// Subscribes every output topic of the services and collects what arrives.
class OutputCollector {
 public:
  OutputCollector(std::uint32_t domain, const std::string& partition, int depth = 10)
      : p_(domain),
        t_risk_(p_, topics::kRisk),
        t_heat_(p_, topics::kHeatmap),
        t_vis_(p_, topics::kVisibility),
        t_limits_(p_, topics::kSpeedLimits),
        t_profile_(p_, topics::kSpeedProfile),
        t_status_(p_, topics::kStatus),
        r_risk_(p_, t_risk_, topics::qosFor(topics::kRisk, depth, partition)),
        r_heat_(p_, t_heat_, topics::qosFor(topics::kHeatmap, depth, partition)),
        r_vis_(p_, t_vis_, topics::qosFor(topics::kVisibility, depth, partition)),
        r_limits_(p_, t_limits_, topics::qosFor(topics::kSpeedLimits, depth, partition)),
        r_profile_(p_, t_profile_, topics::qosFor(topics::kSpeedProfile, depth, partition)),
        r_status_(p_, t_status_, topics::qosFor(topics::kStatus, depth, partition)),
        ws_(p_) {
    ws_.attach(r_risk_);
    ws_.attach(r_heat_);
    ws_.attach(r_vis_);
    ws_.attach(r_limits_);
    ws_.attach(r_profile_);
    ws_.attach(r_status_);
  }

  /// Takes what is there now.
  void spinOnce(std::chrono::milliseconds wait) {
    ws_.wait(wait);
    r_risk_.take([&](const msg::Image& m, const SampleInfo&) {
      risk.push_back({toSeconds(m.header.stamp), copyImage(m)});
    });
    r_heat_.take([&](const msg::Image& m, const SampleInfo&) {
      heatmaps.push_back({toSeconds(m.header.stamp), copyImage(m)});
    });
    r_vis_.take([&](const msg::OccupancyGrid& m, const SampleInfo&) {
      ReceivedGrid g;
      g.stamp_s = toSeconds(m.header.stamp);
      g.geometry = geometryOf(m);
      g.grid = fromOccupancyGrid(m);
      g.resolution = m.info.resolution;
      visibility.push_back(std::move(g));
    });
    r_limits_.take([&](const msg::SpeedLimits& m, const SampleInfo&) {
      limits.push_back(fromSpeedLimits(m));
    });
    r_profile_.take([&](const msg::SpeedProfile& m, const SampleInfo&) {
      profiles.push_back({toSeconds(m.header.stamp), fromSpeedProfile(m)});
    });
    r_status_.take([&](const msg::ServiceStatus& m, const SampleInfo&) {
      status.push_back({toSeconds(m.header.stamp), m.node, m.received, m.rejected, m.published,
                        m.failed, m.last_rejection, m.misregistered,
                        m.last_misregistration != nullptr ? m.last_misregistration : "",
                        m.degenerate, m.input_gaps, m.stalls, m.stale, m.input_age_s,
                        m.last_fault != nullptr ? m.last_fault : ""});
    });
  }

  /// Spins until pred() holds or timeout passes. @returns pred().
  bool spinUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!pred() && std::chrono::steady_clock::now() < deadline) {
      spinOnce(std::chrono::milliseconds(50));
    }
    return pred();
  }

  /// The newest status of `node` (nullptr if none yet).
  const ReceivedStatus* lastStatus(const std::string& node) const {
    for (auto it = status.rbegin(); it != status.rend(); ++it) {
      if (it->node == node) {
        return &*it;
      }
    }
    return nullptr;
  }

  std::vector<ReceivedImage> risk, heatmaps;
  std::vector<ReceivedGrid> visibility;
  std::vector<StampedLimits> limits;
  std::vector<ReceivedProfile> profiles;
  std::vector<ReceivedStatus> status;

 private:
  Participant p_;
  Topic<msg::Image> t_risk_, t_heat_;
  Topic<msg::OccupancyGrid> t_vis_;
  Topic<msg::SpeedLimits> t_limits_;
  Topic<msg::SpeedProfile> t_profile_;
  Topic<msg::ServiceStatus> t_status_;
  Reader<msg::Image> r_risk_, r_heat_;
  Reader<msg::OccupancyGrid> r_vis_;
  Reader<msg::SpeedLimits> r_limits_;
  Reader<msg::SpeedProfile> r_profile_;
  Reader<msg::ServiceStatus> r_status_;
  WaitSet ws_;
};

/// Calls probe(k) (k = 0, 1, ...), which publishes one sample, until `node`'s status counts
/// `at_least` received messages. A writer matched to a service's reader is not yet known to that
/// reader; the sensor readers are BEST_EFFORT and VOLATILE, so what a writer sends before that is
/// lost (a RELIABLE TRANSIENT_LOCAL reader would have been sent it later). Writers created earlier
/// by the same participant are known by then too (discovery is delivered in order).
inline bool waitUntilHeard(OutputCollector& out, const std::string& node,
                           const std::function<void(int)>& probe, std::chrono::milliseconds timeout,
                           std::uint64_t at_least = 1) {
  int k = 0;
  return out.spinUntil(
      [&] {
        const ReceivedStatus* s = out.lastStatus(node);
        if (s != nullptr && s->received >= at_least) {
          return true;
        }
        probe(k++);
        out.spinOnce(std::chrono::milliseconds(100));
        return false;
      },
      timeout);
}

/// The offline FramePipeline's output for one recording frame fed exactly as the services receive
/// it: `cloud` (the frame's, possibly edited) and its ego state through their DDS conversions,
/// stamped `stamp_s`.
inline services::FrameOutput processAsReceived(services::FramePipeline& pipeline,
                                               const services::Recording& scene,
                                               const srq::PointCloud& cloud,
                                               const services::RecordingFrame& f, double stamp_s) {
  PointCloud2Message cm = toPointCloud2(cloud, {stamp_s, "base_link"});
  StampedEgoState ego;
  ego.stamp_s = stamp_s;
  ego.pose_map = f.ego_pose_map;
  ego.speed_mps = f.speed_mps;
  ego.accel_mps2 = f.accel_mps2;
  EgoStateMessage em = toEgoStateMessage(ego, "map");
  return pipeline.process(
      makeFrameInput(scene, fromPointCloud2(cm.view()), fromEgoState(em.view())));
}

/// Stamp equality after the Time round trip ([s]; Time has ns resolution, the double ~60 ns at
/// 3e8 s).
inline bool sameStamp(double a, double b) { return std::abs(a - b) < 1e-6; }

}  // namespace srq::dds::test

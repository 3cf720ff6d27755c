// srq-monitor: subscribes the services' outputs (rt/speed_limits, rt/speed_profile,
// rt/occlusion_risk/heatmap, rt/srq/status) and prints one line per message, so the services can
// be watched without ROS 2. Optionally saves every heatmap as PNG. Exits after --frames speed
// profiles (and, with --save-heatmaps, their heatmaps), after --timeout, or on SIGINT/SIGTERM.
//
// Exit status: 0 when --frames profiles arrived (or none were asked for), 1 when the timeout
// passed first, 2 on a usage or DDS error.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/service_main.hpp"
#include "srq/services/dds/signals.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/heatmap.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace dds = srq::dds;
namespace topics = srq::dds::topics;

struct MonitorArgs {
  std::optional<int> domain_id;
  std::string partition;
  int frames = 0;
  double timeout_s = 0.0;
  std::string heatmap_dir;
  int depth = 10;
};

/// Stamps as printed and as keys: nanoseconds (the Time message's resolution).
long long stampKey(double stamp_s) { return std::llround(stamp_s * 1e9); }

std::string fixed(double v, int decimals) { return srq::formatted("%.*f", decimals, v); }

std::string stampText(double stamp_s) { return fixed(stamp_s, 6); }

class Monitor {
 public:
  /// @param domain a.domain_id checked (dds::domainOption)
  Monitor(MonitorArgs a, std::optional<std::uint32_t> domain)
      : args_(std::move(a)),
        participant_(domain),
        t_limits_(participant_, topics::kSpeedLimits),
        t_profile_(participant_, topics::kSpeedProfile),
        t_heatmap_(participant_, topics::kHeatmap),
        t_status_(participant_, topics::kStatus),
        r_limits_(participant_, t_limits_, qos(topics::kSpeedLimits)),
        r_profile_(participant_, t_profile_, qos(topics::kSpeedProfile)),
        r_heatmap_(participant_, t_heatmap_, qos(topics::kHeatmap)),
        r_status_(participant_, t_status_, qos(topics::kStatus)),
        waitset_(participant_) {
    waitset_.attach(r_limits_);
    waitset_.attach(r_profile_);
    waitset_.attach(r_heatmap_);
    waitset_.attach(r_status_);
  }

  /// @returns the process exit status.
  int run(const std::atomic<bool>& stop) {
    std::printf("srq-monitor: listening on domain %u%s for %s, %s, %s, %s\n",
                participant_.domainId(),
                args_.partition.empty() ? "" : (", partition " + args_.partition).c_str(),
                topics::kSpeedLimits, topics::kSpeedProfile, topics::kHeatmap, topics::kStatus);
    std::fflush(stdout);
    const auto t0 = Clock::now();
    std::optional<Clock::time_point> done_at;
    for (;;) {
      if (stop.load()) {
        break;
      }
      if (args_.timeout_s > 0.0 &&
          Clock::now() - t0 > std::chrono::duration<double>(args_.timeout_s)) {
        break;
      }
      waitset_.wait(std::chrono::milliseconds(50));
      takeAll();
      if (args_.frames > 0 && profiles_.size() >= static_cast<std::size_t>(args_.frames)) {
        // With --save-heatmaps also wait (a bounded while) for the heatmaps of those frames: the
        // perception service publishes them after the limits, so they may follow the profile.
        if (!done_at) {
          done_at = Clock::now();
        }
        if (!waitingForHeatmaps() || Clock::now() - *done_at > std::chrono::seconds(5)) {
          break;
        }
      }
    }
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const bool complete =
        args_.frames <= 0 || profiles_.size() >= static_cast<std::size_t>(args_.frames);
    std::printf(
        "srq-monitor: %zu speed profile(s), %zu speed limit(s), %zu heatmap(s)%s in %.1f s%s\n",
        profiles_.size(), limits_.size(), heatmaps_seen_,
        args_.heatmap_dir.empty() ? ""
                                  : (" (" + std::to_string(heatmaps_saved_) + " saved)").c_str(),
        wall_s,
        complete ? ""
                 : (stop.load()
                        ? ", interrupted"
                        : ", timed out waiting for " + std::to_string(args_.frames) + " frame(s)")
                       .c_str());
    std::fflush(stdout);
    return complete ? 0 : 1;
  }

 private:
  dds::Qos qos(const char* topic) const {
    return topics::qosFor(topic, args_.depth, args_.partition);
  }

  bool waitingForHeatmaps() const {
    if (args_.heatmap_dir.empty()) {
      return false;
    }
    return std::ranges::any_of(profiles_,
                               [&](long long k) { return !heatmap_stamps_.contains(k); });
  }

  void takeAll() {
    r_limits_.take([&](const dds::msg::SpeedLimits& m, const dds::SampleInfo&) {
      guarded(topics::kSpeedLimits, [&] {
        const dds::StampedLimits l = dds::fromSpeedLimits(m);
        limits_.insert(stampKey(l.header.stamp_s));
        std::size_t limited = 0;
        for (const auto& c : l.limits.clusters) {
          limited += c.hasLimit() ? 1U : 0U;
        }
        std::printf(
            "%-26s stamp %s: ego s %.1f m, limit %.2f m/s at the ego, %zu occlusion limit(s)%s\n",
            topics::kSpeedLimits, stampText(l.header.stamp_s).c_str(), l.ego_s_m,
            l.limits.vLimitAt(l.ego_s_m), limited,
            l.limits.stop_s_m ? (", stop at s " + fixed(*l.limits.stop_s_m, 1) + " m").c_str()
                              : "");
      });
    });
    r_profile_.take([&](const dds::msg::SpeedProfile& m, const dds::SampleInfo&) {
      guarded(topics::kSpeedProfile, [&] {
        const double stamp = dds::toSeconds(m.header.stamp);
        const srq::planning::SpeedProfile p = dds::fromSpeedProfile(m);
        const bool first = profiles_.insert(stampKey(stamp)).second;
        std::printf("%-26s stamp %s: frame %zu, %zu points over %.1f s, v %.2f -> %.2f m/s, %s\n",
                    topics::kSpeedProfile, stampText(stamp).c_str(), profiles_.size(),
                    p.v_mps.size(), p.t_s.empty() ? 0.0 : p.t_s.back() - p.t_s.front(),
                    p.v_mps.empty() ? 0.0 : p.v_mps.front(), p.v_mps.empty() ? 0.0 : p.v_mps.back(),
                    (std::string(srq::planning::toString(p.summary.status)) +
                     (first ? "" : " (repeated stamp)"))
                        .c_str());
      });
    });
    r_heatmap_.take([&](const dds::msg::Image& m, const dds::SampleInfo&) {
      guarded(topics::kHeatmap, [&] { onHeatmap(m); });
    });
    r_status_.take([&](const dds::msg::ServiceStatus& m, const dds::SampleInfo&) {
      const std::string node = m.node != nullptr ? m.node : "";
      const std::string line =
          "received " + std::to_string(m.received) + ", rejected " + std::to_string(m.rejected) +
          ", published " + std::to_string(m.published) + ", failed " + std::to_string(m.failed) +
          ", misregistered " + std::to_string(m.misregistered) +
          (m.last_misregistration != nullptr && *m.last_misregistration != '\0'
               ? std::string(" (") + m.last_misregistration + ")"
               : std::string()) +
          ", degenerate " + std::to_string(m.degenerate) + ", gaps " +
          std::to_string(m.input_gaps) + ", stalls " + std::to_string(m.stalls) +
          (m.stale ? ", STALE" : "") +
          (m.last_fault != nullptr && *m.last_fault != '\0'
               ? std::string("; last fault: ") + m.last_fault
               : std::string());
      // Heartbeats repeat the counters: print a node's status only when it changed.
      if (status_[node] != line) {
        status_[node] = line;
        std::printf(
            "%-26s %s: %s%s%s\n", topics::kStatus, node.c_str(), line.c_str(),
            m.last_rejection != nullptr && *m.last_rejection != '\0' ? "; last rejection: " : "",
            m.last_rejection != nullptr ? m.last_rejection : "");
      }
    });
    std::fflush(stdout);
  }

  void onHeatmap(const dds::msg::Image& m) {
    dds::validateImage(m);
    const double stamp = dds::toSeconds(m.header.stamp);
    ++heatmaps_seen_;
    heatmap_stamps_.insert(stampKey(stamp));
    const std::string encoding = m.encoding != nullptr ? m.encoding : "";
    std::string saved;
    if (!args_.heatmap_dir.empty()) {
      if (encoding != "rgb8") {
        throw srq::InputError("encoding '" + encoding + "': only rgb8 heatmaps are saved");
      }
      srq::services::RgbImage img;
      img.width = static_cast<int>(m.width);
      img.height = static_cast<int>(m.height);
      img.rgb.reserve(static_cast<std::size_t>(m.width) * m.height * 3U);
      for (std::uint32_t y = 0; y < m.height; ++y) {
        const std::uint8_t* row = m.data._buffer + static_cast<std::size_t>(y) * m.step;
        img.rgb.insert(img.rgb.end(), row, row + static_cast<std::size_t>(m.width) * 3U);
      }
      const std::string path =
          (std::filesystem::path(args_.heatmap_dir) / ("heatmap_" + stampText(stamp) + ".png"))
              .string();
      srq::services::writePng(img, path);
      ++heatmaps_saved_;
      saved = " -> " + path;
    }
    std::printf("%-26s stamp %s: %ux%u %s%s\n", topics::kHeatmap, stampText(stamp).c_str(), m.width,
                m.height, encoding.c_str(), saved.c_str());
  }

  /// A malformed sample is reported and skipped; the monitor keeps listening.
  template <typename F>
  void guarded(const char* topic, F&& f) {
    try {
      f();
    } catch (const srq::Error& e) {
      std::fprintf(stderr, "srq-monitor: %s: sample skipped: %s\n", topic, e.what());
    }
  }

  MonitorArgs args_;
  dds::Participant participant_;
  dds::Topic<dds::msg::SpeedLimits> t_limits_;
  dds::Topic<dds::msg::SpeedProfile> t_profile_;
  dds::Topic<dds::msg::Image> t_heatmap_;
  dds::Topic<dds::msg::ServiceStatus> t_status_;
  dds::Reader<dds::msg::SpeedLimits> r_limits_;
  dds::Reader<dds::msg::SpeedProfile> r_profile_;
  dds::Reader<dds::msg::Image> r_heatmap_;
  dds::Reader<dds::msg::ServiceStatus> r_status_;
  dds::WaitSet waitset_;
  std::set<long long> limits_;
  std::set<long long> profiles_;
  std::set<long long> heatmap_stamps_;
  std::size_t heatmaps_seen_ = 0;
  std::size_t heatmaps_saved_ = 0;
  std::map<std::string, std::string> status_;
};

}  // namespace

int main(int argc, char** argv) {
  MonitorArgs a;
  auto add_options = [&a](CLI::App& app) {
    dds::addDomainOptions(app, a.domain_id, a.partition);
    app.add_option("--frames", a.frames,
                   "exit after this many speed profiles (distinct stamps; 0: run until --timeout "
                   "or Ctrl-C)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--timeout", a.timeout_s, "[s] give up after this long (0: never)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--save-heatmaps", a.heatmap_dir,
                   "directory (created) for every heatmap as heatmap_<stamp>.png");
    app.add_option("--depth", a.depth, "KEEP_LAST history depth (as the services')")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
  };
  return dds::runToolMain(
      argc, argv, "srq-monitor",
      "prints one line per message of the srq services' outputs (rt/speed_limits, "
      "rt/speed_profile, rt/occlusion_risk/heatmap, rt/srq/status) and optionally saves the "
      "heatmaps as PNG. Exit status 0 when --frames profiles arrived, 1 on --timeout first.",
      add_options, [&a] {
        const std::optional<std::uint32_t> domain = dds::domainOption(a.domain_id);
        if (!a.heatmap_dir.empty()) {
          std::error_code ec;
          std::filesystem::create_directories(a.heatmap_dir, ec);
          if (ec) {
            throw srq::IoError(a.heatmap_dir + ": cannot create directory (" + ec.message() + ")");
          }
        }
        const auto& stop = dds::installStopSignals();
        Monitor monitor(a, domain);
        return monitor.run(stop);
      });
}

// Soak of the DDS chain (run by scripts/soak, not a ctest): srq-replay --restamp loops the AV2
// sample at --rate Hz for --minutes; srq-perception-service and srq-planner-service run as
// separate processes; this program receives every output, samples both services' resident memory
// (VmRSS from /proc) every --sample-s, and measures latency (reception wall time - header.stamp,
// the replay's wall clock at publication, same host) in one-minute windows. It prints a report
// and exits 1 when, after the warm-up, RSS grew by more than --max-rss-growth %, a frame was lost
// on the RELIABLE outputs (rt/speed_limits, rt/speed_profile), or the p99 latency drifted (the
// median window p99 of the last third of the run over that of the first third, beyond
// --max-p99-drift and 5 ms).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>

#include "dds/measure_utils.hpp"
#include "dds/service_utils.hpp"

namespace {

using namespace std::chrono_literals;
using srq::dds::test::ChildProcess;
using srq::dds::test::quantile;
using srq::dds::test::rssKb;
using srq::dds::test::wallNow;

double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

struct RssSample {
  double t_s = 0.0;  ///< [s] since the replay started
  long perception_kb = 0;
  long planner_kb = 0;
};

struct Window {
  int minute = 0;
  std::size_t limits = 0, profiles = 0;
  double limits_p50 = 0, limits_p99 = 0, profile_p50 = 0, profile_p99 = 0;  // [ms]
  long rss_perception_kb = 0, rss_planner_kb = 0;                           // last sample
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds_soak: long run of replay -> perception -> planner (see scripts/soak)"};
  double minutes = 30.0, rate_hz = 10.0, warmup_min = -1.0, sample_s = 5.0;
  double max_rss_growth_pct = 2.0, max_p99_drift = 1.5;
  int domain = 9;
  std::string out_dir;
  app.add_option("--minutes", minutes, "[min] replay duration")->capture_default_str();
  app.add_option("--rate", rate_hz, "[Hz] replay rate")->capture_default_str();
  app.add_option("--warmup", warmup_min,
                 "[min] excluded from the RSS and drift checks (default: 10 % of the run, "
                 "0.5 to 3 min)");
  app.add_option("--sample-s", sample_s, "[s] RSS sampling period")->capture_default_str();
  app.add_option("--max-rss-growth", max_rss_growth_pct, "[%] allowed RSS growth after warm-up")
      ->capture_default_str();
  app.add_option("--max-p99-drift", max_p99_drift, "[-] allowed ratio of late to early p99")
      ->capture_default_str();
  app.add_option("--domain-id", domain, "DDS domain id")->capture_default_str();
  app.add_option("--out", out_dir, "directory for the logs and CSVs (default: a temp dir)");
  CLI11_PARSE(app, argc, argv);
  if (warmup_min < 0.0) {
    warmup_min = std::clamp(0.1 * minutes, 0.5, 3.0);
  }
  const double duration_s = 60.0 * minutes;
  const double warmup_s = 60.0 * warmup_min;

  srq::dds::test::useLoopbackConfig();
  const std::string dir = out_dir.empty() ? srq::dds::test::makeTestDir("soak") : out_dir;
  std::filesystem::create_directories(dir);
  const std::string partition = srq::dds::test::uniquePartition("soak");
  const std::string config =
      srq::dds::test::writeServiceConfig(dir, static_cast<std::uint32_t>(domain), partition);
  std::printf("srq soak: %.1f min at %.1f Hz, warm-up %.1f min, RSS every %.0f s; logs in %s\n",
              minutes, rate_hz, warmup_min, sample_s, dir.c_str());
  std::fflush(stdout);

  srq::dds::test::OutputCollector out(static_cast<std::uint32_t>(domain), partition, 50);
  ChildProcess perception({SRQ_PERCEPTION_BIN, "--config", config, "--log-level", "warn"},
                          dir + "/perception.log");
  ChildProcess planner({SRQ_PLANNER_BIN, "--config", config, "--log-level", "warn"},
                       dir + "/planner.log");
  if (!out.spinUntil(
          [&] { return out.lastStatus("srq_perception") && out.lastStatus("srq_planner"); }, 60s)) {
    std::fprintf(stderr, "srq soak: services did not start\n%s%s", perception.log().c_str(),
                 planner.log().c_str());
    return 1;
  }
  ChildProcess replay({SRQ_REPLAY_BIN, "--recording", srq::dds::test::kAv2Recording, "--rate",
                       std::to_string(rate_hz), "--duration", std::to_string(duration_s),
                       "--restamp", "--domain-id", std::to_string(domain), "--partition", partition,
                       "--wait-readers", "1", "--depth", "50"},
                      dir + "/replay.log");

  std::map<double, double> limits_ms, profile_ms;  // stamp -> latency [ms]
  std::map<std::string, srq::dds::test::ReceivedStatus> last_status;
  std::vector<RssSample> rss;
  const double t0 = wallNow();
  double next_sample = t0;
  double last_output = t0;
  int reported_minute = 0;
  bool replay_done = false;
  const auto expected_frames = static_cast<std::size_t>(std::llround(duration_s * rate_hz));
  while (true) {
    out.spinOnce(20ms);
    const double now = wallNow();
    for (const srq::dds::StampedLimits& l : out.limits) {
      limits_ms[l.header.stamp_s] = 1e3 * (now - l.header.stamp_s);
      last_output = now;
    }
    for (const auto& p : out.profiles) {
      profile_ms[p.stamp_s] = 1e3 * (now - p.stamp_s);
      last_output = now;
    }
    for (const auto& s : out.status) {
      last_status[s.node] = s;
    }
    out.limits.clear();
    out.profiles.clear();
    out.risk.clear();
    out.heatmaps.clear();
    out.visibility.clear();
    out.status.clear();
    if (now >= next_sample) {
      rss.push_back({now - t0, rssKb(perception.pid()), rssKb(planner.pid())});
      next_sample += sample_s;
    }
    const int minute = static_cast<int>((now - t0) / 60.0);
    if (minute > reported_minute) {
      reported_minute = minute;
      std::printf(
          "  minute %3d: %zu limits, %zu profiles received; RSS perception %ld kB, "
          "planner %ld kB\n",
          minute, limits_ms.size(), profile_ms.size(), rss.back().perception_kb,
          rss.back().planner_kb);
      std::fflush(stdout);
    }
    if (!replay_done && !replay.running()) {
      replay_done = true;
    }
    // Done when every frame's profile is in, or nothing came for 10 s after the replay ended.
    if (replay_done && (profile_ms.size() >= expected_frames || now - last_output > 10.0)) {
      break;
    }
    if (now - t0 > duration_s + 300.0) {
      std::fprintf(stderr, "srq soak: timeout\n");
      break;
    }
  }
  out.spinOnce(500ms);
  for (const auto& s : out.status) {
    last_status[s.node] = s;
  }
  rss.push_back({wallNow() - t0, rssKb(perception.pid()), rssKb(planner.pid())});
  const std::string replay_log = replay.log();
  std::size_t published = 0;
  std::smatch m;
  if (std::regex_search(replay_log, m, std::regex("published ([0-9]+) frames"))) {
    published = std::stoul(m[1]);
  }

  // Per-minute windows by stamp (publication time) since the start.
  std::map<int, std::vector<double>> wl, wp;
  for (const auto& [stamp, ms] : limits_ms) {
    wl[static_cast<int>((stamp - t0) / 60.0)].push_back(ms);
  }
  for (const auto& [stamp, ms] : profile_ms) {
    wp[static_cast<int>((stamp - t0) / 60.0)].push_back(ms);
  }
  std::vector<Window> windows;
  for (const auto& [minute, v] : wp) {
    Window w;
    w.minute = minute;
    w.profiles = v.size();
    w.profile_p50 = quantile(v, 0.5);
    w.profile_p99 = quantile(v, 0.99);
    w.limits = wl[minute].size();
    w.limits_p50 = quantile(wl[minute], 0.5);
    w.limits_p99 = quantile(wl[minute], 0.99);
    for (const RssSample& s : rss) {
      if (s.t_s < 60.0 * (minute + 1)) {
        w.rss_perception_kb = s.perception_kb;
        w.rss_planner_kb = s.planner_kb;
      }
    }
    windows.push_back(w);
  }
  {
    std::ofstream csv(dir + "/rss.csv");
    csv << "t_s,perception_kb,planner_kb\n";
    for (const RssSample& s : rss) {
      csv << s.t_s << "," << s.perception_kb << "," << s.planner_kb << "\n";
    }
    std::ofstream wcsv(dir + "/windows.csv");
    wcsv << "minute,limits,limits_p50_ms,limits_p99_ms,profiles,profile_p50_ms,profile_p99_ms,"
            "rss_perception_kb,rss_planner_kb\n";
    for (const Window& w : windows) {
      wcsv << w.minute << "," << w.limits << "," << w.limits_p50 << "," << w.limits_p99 << ","
           << w.profiles << "," << w.profile_p50 << "," << w.profile_p99 << ","
           << w.rss_perception_kb << "," << w.rss_planner_kb << "\n";
    }
  }

  std::printf("\nsrq soak report (%.1f min at %.1f Hz, warm-up %.1f min)\n", minutes, rate_hz,
              warmup_min);
  std::printf("%6s %8s %9s %9s %8s %9s %9s %12s %10s\n", "minute", "limits", "p50 ms", "p99 ms",
              "profiles", "p50 ms", "p99 ms", "RSS perc kB", "RSS plan kB");
  for (const Window& w : windows) {
    std::printf("%6d %8zu %9.1f %9.1f %8zu %9.1f %9.1f %12ld %10ld\n", w.minute, w.limits,
                w.limits_p50, w.limits_p99, w.profiles, w.profile_p50, w.profile_p99,
                w.rss_perception_kb, w.rss_planner_kb);
  }
  std::vector<std::string> failures;

  // Frames: every published cloud gives one limits and one profile message.
  const std::size_t lost_limits = published > limits_ms.size() ? published - limits_ms.size() : 0;
  const std::size_t lost_profiles =
      published > profile_ms.size() ? published - profile_ms.size() : 0;
  std::printf(
      "frames: replay published %zu, limits received %zu, profiles received %zu "
      "(lost %zu / %zu)\n",
      published, limits_ms.size(), profile_ms.size(), lost_limits, lost_profiles);
  for (const auto& [node, s] : last_status) {
    std::printf(
        "status %s: received %lu, rejected %lu, published %lu, failed %lu, gaps %lu, "
        "stalls %lu, degenerate %lu\n",
        node.c_str(), static_cast<unsigned long>(s.received),
        static_cast<unsigned long>(s.rejected), static_cast<unsigned long>(s.published),
        static_cast<unsigned long>(s.failed), static_cast<unsigned long>(s.input_gaps),
        static_cast<unsigned long>(s.stalls), static_cast<unsigned long>(s.degenerate));
  }
  if (published == 0 || lost_limits > 0 || lost_profiles > 0) {
    failures.push_back("frames lost (or none published)");
  }

  // RSS: median of the first minute after warm-up vs the median of the last minute.
  const double t_end = rss.back().t_s;
  auto medianRss = [&](double from_s, double to_s, bool perc) {
    std::vector<double> v;
    for (const RssSample& s : rss) {
      if (s.t_s >= from_s && s.t_s < to_s) {
        v.push_back(static_cast<double>(perc ? s.perception_kb : s.planner_kb));
      }
    }
    return median(v);
  };
  for (const bool perc : {true, false}) {
    const double base = medianRss(warmup_s, warmup_s + 60.0, perc);
    const double end = medianRss(t_end - 60.0, t_end + 1.0, perc);
    double peak = 0.0;
    for (const RssSample& s : rss) {
      if (s.t_s >= warmup_s) {
        peak = std::max(peak, static_cast<double>(perc ? s.perception_kb : s.planner_kb));
      }
    }
    const double growth = 100.0 * (end - base) / base;
    std::printf("RSS %-10s after warm-up %.0f kB, last minute %.0f kB (%+.2f %%), peak %.0f kB\n",
                perc ? "perception" : "planner", base, end, growth, peak);
    if (!(growth <= max_rss_growth_pct)) {
      failures.push_back(std::string("RSS of the ") + (perc ? "perception" : "planner") +
                         " service grew by more than " + std::to_string(max_rss_growth_pct) + " %");
    }
  }

  // p99 drift: median window p99 of the last third of the post-warm-up windows vs the first.
  std::vector<double> p99s;
  for (const Window& w : windows) {
    // Whole windows after the warm-up only (the last one may be partial).
    if (60.0 * w.minute >= warmup_s && 60.0 * (w.minute + 1) <= duration_s) {
      p99s.push_back(w.profile_p99);
    }
  }
  std::vector<double> all_prof;
  for (const auto& [stamp, ms] : profile_ms) {
    if (stamp - t0 >= warmup_s) {
      all_prof.push_back(ms);
    }
  }
  std::printf(
      "latency cloud -> rt/speed_profile after warm-up: p50 %.1f ms, p99 %.1f ms, max %.1f "
      "ms\n",
      quantile(all_prof, 0.5), quantile(all_prof, 0.99), quantile(all_prof, 1.0));
  if (p99s.size() >= 3) {
    const std::size_t third = p99s.size() / 3;
    const double early = median(std::vector<double>(p99s.begin(), p99s.begin() + third));
    const double late = median(std::vector<double>(p99s.end() - third, p99s.end()));
    std::printf(
        "p99 drift: median window p99 %.1f ms (first third) -> %.1f ms (last third), "
        "ratio %.2f\n",
        early, late, late / early);
    if (late > max_p99_drift * early && late - early > 5.0) {
      failures.push_back("p99 latency drifted");
    }
  } else {
    std::printf("p99 drift: fewer than 3 whole windows after warm-up, not checked\n");
  }

  const int pe = perception.terminate(SIGTERM, 20s);
  const int pl = planner.terminate(SIGTERM, 20s);
  std::printf("services exit status: perception %d, planner %d\n", pe, pl);
  if (pe != 0 || pl != 0) {
    failures.push_back("a service did not exit cleanly");
  }
  if (failures.empty()) {
    std::printf("srq soak: PASS\n");
    return 0;
  }
  for (const std::string& f : failures) {
    std::printf("srq soak: FAIL: %s\n", f.c_str());
  }
  return 1;
}

// End-to-end latency of the DDS stack on loopback: srq-replay --restamp
// publishes the AV2 sample's clouds at --rate Hz for --duration s; srq-perception-service and
// srq-planner-service run as separate processes; this program receives rt/speed_limits and
// rt/speed_profile and reports, per output, latency = reception wall time - header.stamp (the
// replay's wall clock at publication, same host), lost frames, and the services' RSS growth
// after warm-up. Not a ctest: run it by hand (see --help).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "dds/measure_utils.hpp"
#include "dds/service_utils.hpp"
#include "services/test_utils.hpp"

namespace {

using namespace std::chrono_literals;
using srq::dds::test::ChildProcess;
using srq::dds::test::quantile;
using srq::dds::test::rssKb;
using srq::dds::test::wallNow;

void report(const char* what, const std::vector<double>& ms) {
  std::printf("  %-22s n=%zu  p50 %.1f ms  p90 %.1f ms  p99 %.1f ms  max %.1f ms\n", what,
              ms.size(), quantile(ms, 0.5), quantile(ms, 0.9), quantile(ms, 0.99),
              ms.empty() ? std::nan("") : *std::max_element(ms.begin(), ms.end()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds_latency_bench: cloud -> speed profile latency of the srq DDS services"};
  double duration_s = 60.0;
  double rate_hz = 10.0;
  double warmup_s = 10.0;
  int domain = 7;
  bool heatmap = true;
  std::string planner_input = "limits";
  std::string risk_map_topic = "rt/occlusion_risk/route_grid";
  std::string service_log = "warn";
  bool memory = false;
  app.add_option("--duration", duration_s, "[s] replay duration");
  app.add_option("--rate", rate_hz, "[Hz] replay rate");
  app.add_option("--warmup", warmup_s, "[s] excluded from the statistics; RSS baseline time");
  app.add_option("--domain-id", domain, "DDS domain id");
  app.add_option("--heatmap", heatmap, "publish the rgb8 heatmap too (true/false)");
  app.add_option("--planner-input", planner_input,
                 "the planner's input: limits (rt/speed_limits) or risk_map (the GridMap on "
                 "--risk-map-topic)");
  app.add_option("--risk-map-topic", risk_map_topic,
                 "with risk_map: rt/occlusion_risk/route_grid (default) or rt/occlusion_risk/grid");
  app.add_option("--service-log-level", service_log, "services' spdlog level (debug: per frame)");
  app.add_option("--memory", memory,
                 "the perception service with the occlusion memory on (risk.memory.enabled)");
  CLI11_PARSE(app, argc, argv);

  srq::dds::test::useLoopbackConfig();
  const std::string dir = srq::dds::test::makeTestDir("latency_bench");
  const std::string partition = srq::dds::test::uniquePartition("bench");
  const std::string config = srq::dds::test::writeServiceConfig(
      dir, static_cast<std::uint32_t>(domain), partition,
      "  planner_input: " + planner_input + "\n  risk_map_topic: " + risk_map_topic + "\n");
  if (memory) {
    // A copy of the shipped srq.yaml with the memory on, in place of the one the config names.
    std::string srq_yaml = srq::test::readText(srq::dds::test::kSrqYaml);
    const std::string off = "    enabled: false ";
    const auto at = srq_yaml.find(off, srq_yaml.find("  memory:\n"));
    if (at == std::string::npos) {
      std::fprintf(stderr, "no risk.memory.enabled in %s\n", srq::dds::test::kSrqYaml.c_str());
      return 1;
    }
    srq_yaml.replace(at, off.size(), "    enabled: true  ");
    const std::string srq_copy = dir + "/srq_memory.yaml";
    srq::test::writeText(srq_copy, srq_yaml);
    std::string text = srq::test::readText(config);
    text.replace(text.find(srq::dds::test::kSrqYaml), srq::dds::test::kSrqYaml.size(), srq_copy);
    srq::test::writeText(config, text);
  }
  if (!heatmap) {
    // writeServiceConfig ends inside `scene:`; rewrite with the heatmap off.
    std::string text = srq::test::readText(config);
    const auto at = text.find("dds:\n");
    text.insert(at + 5, "  publish_heatmap: false\n");
    srq::test::writeText(config, text);
  }
  std::printf("config %s, partition %s\n", config.c_str(), partition.c_str());

  srq::dds::test::OutputCollector out(static_cast<std::uint32_t>(domain), partition, 50);
  std::vector<std::string> pargs{SRQ_PERCEPTION_BIN, "--config", config, "--log-level",
                                 service_log};
  std::vector<std::string> largs{SRQ_PLANNER_BIN, "--config", config, "--log-level", service_log};
  ChildProcess perception(pargs, dir + "/perception.log");
  ChildProcess planner(largs, dir + "/planner.log");
  if (!out.spinUntil(
          [&] {
            return out.lastStatus("srq_perception") != nullptr &&
                   out.lastStatus("srq_planner") != nullptr;
          },
          60s)) {
    std::fprintf(stderr, "services did not start\n%s%s", perception.log().c_str(),
                 planner.log().c_str());
    return 1;
  }
  ChildProcess replay({SRQ_REPLAY_BIN, "--recording", srq::dds::test::kAv2Recording, "--rate",
                       std::to_string(rate_hz), "--duration", std::to_string(duration_s),
                       "--restamp", "--domain-id", std::to_string(domain), "--partition", partition,
                       "--wait-readers", "1", "--depth", "50"},
                      dir + "/replay.log");

  std::map<double, double> limits_ms;  // stamp -> latency
  std::map<double, double> profile_ms;
  std::size_t seen_limits = 0;
  std::size_t seen_profiles = 0;
  const double t_start = wallNow();
  long rss_p0 = 0;
  long rss_l0 = 0;
  bool replay_done = false;
  double last_output = wallNow();
  const auto expected_frames = static_cast<std::size_t>(std::llround(duration_s * rate_hz));
  while (true) {
    out.spinOnce(20ms);
    const double now = wallNow();
    if (!out.limits.empty() || !out.profiles.empty()) {
      last_output = now;
    }
    for (; seen_limits < out.limits.size(); ++seen_limits) {
      limits_ms[out.limits[seen_limits].header.stamp_s] =
          1e3 * (now - out.limits[seen_limits].header.stamp_s);
    }
    for (; seen_profiles < out.profiles.size(); ++seen_profiles) {
      profile_ms[out.profiles[seen_profiles].stamp_s] =
          1e3 * (now - out.profiles[seen_profiles].stamp_s);
    }
    out.limits.clear();
    out.profiles.clear();
    out.risk.clear();
    out.heatmaps.clear();
    out.visibility.clear();
    seen_limits = seen_profiles = 0;
    if (rss_p0 == 0 && now - t_start >= warmup_s) {
      rss_p0 = rssKb(perception.pid());
      rss_l0 = rssKb(planner.pid());
    }
    if (!replay_done && !replay.running()) {
      replay_done = true;
    }
    // Done when every frame's profile is in, or nothing came for 10 s after the replay ended.
    if (replay_done && (profile_ms.size() >= expected_frames || now - last_output > 10.0)) {
      break;
    }
    if (now - t_start > duration_s + 120.0) {
      std::fprintf(stderr, "timeout\n");
      break;
    }
  }
  const long rss_p1 = rssKb(perception.pid());
  const long rss_l1 = rssKb(planner.pid());
  const std::string replay_log = replay.log();

  // Statistics after warm-up (by stamp: publication time).
  std::vector<double> lim;
  std::vector<double> prof;
  for (const auto& [stamp, ms] : limits_ms) {
    if (stamp - t_start >= warmup_s) {
      lim.push_back(ms);
    }
  }
  for (const auto& [stamp, ms] : profile_ms) {
    if (stamp - t_start >= warmup_s) {
      prof.push_back(ms);
    }
  }
  const std::size_t expected = expected_frames;
  std::printf("replay: %s", replay_log.c_str());
  std::printf(
      "frames published %zu, limits received %zu, profiles received %zu, lost %zd\n", expected,
      limits_ms.size(), profile_ms.size(),
      static_cast<std::ptrdiff_t>(expected) - static_cast<std::ptrdiff_t>(profile_ms.size()));
  std::printf("latency after %.0f s warm-up (publication of the cloud -> reception):\n", warmup_s);
  report("rt/speed_limits", lim);
  report("rt/speed_profile", prof);
  auto growth = [](long a, long b) { return a > 0 ? 100.0 * double(b - a) / double(a) : 0.0; };
  std::printf("RSS perception %ld kB -> %ld kB (%+.2f %%), planner %ld kB -> %ld kB (%+.2f %%)\n",
              rss_p0, rss_p1, growth(rss_p0, rss_p1), rss_l0, rss_l1, growth(rss_l0, rss_l1));
  const int pe = perception.terminate(SIGTERM, 20s);
  const int pl = planner.terminate(SIGTERM, 20s);
  std::printf("services exit status: perception %d, planner %d\n", pe, pl);
  return 0;
}

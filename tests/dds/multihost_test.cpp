// The services across hosts: three network namespaces joined by a bridge (private addresses
// 10.77.X.0/24 of this test only), srq-replay, the perception service and the planner service
// one per namespace, each with a Cyclone config bound to its own veth; this process subscribes
// from a fourth veth on the same bridge.
//
//   ns a: srq-replay 10.77.X.1 --rt/points, rt/ego_state--> ns b: perception 10.77.X.2
//   ns b --rt/speed_limits--> ns c: planner 10.77.X.3 --rt/speed_profile--> this test 10.77.X.254
//
// Cases: clean links (every frame reaches rt/speed_profile and equals the offline pipeline);
// tc netem 5 % loss + 20 ms delay on every link (reliable outputs complete and in order); kill -9
// and restart of the perception service mid-stream (the planner resumes, nothing crashes).
// Latency (ego state written -> profile received) and delivered/sent are printed per case.
//
// Needs root with `ip netns`, veth and bridge; otherwise GTEST_SKIP says why. Without tc netem
// in the kernel the lossy case injects the loss in Cyclone (no delay) and says so. Frames per
// case: SRQ_MULTIHOST_FRAMES (default 100 at 10 Hz; the full run is 600); link MTU:
// SRQ_MULTIHOST_MTU (default 9000, jumbo frames; 1500 for plain Ethernet). Nothing leaves the
// namespaces and the bridge; they are removed even when a case fails.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dds/measure_utils.hpp"
#include "dds/process_utils.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/services/config_dds.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/perception_node.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/frame_pipeline.hpp"

namespace srq::dds {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using test::ChildProcess;
using test::quantile;
using test::wallNow;

const std::string kRecording = std::string(SRQ_DATA_DIR) + "/samples/av2_7fab2350/recording.yaml";
const std::string kSrqYaml = std::string(SRQ_SOURCE_DIR) + "/services/config/srq.yaml";
constexpr double kRateHz = 10.0;

bool run(const std::string& cmd) {
  return std::system((cmd + " >/dev/null 2>&1").c_str()) == 0;  // NOLINT(cert-env33-c)
}

/// The namespaces, veths and bridge of one test process; the destructor removes them.
class Network {
 public:
  /// @param mtu [bytes] of every veth and the bridge
  explicit Network(int mtu)
      : tag_(std::to_string(::getpid() % 100000)), subnet_(::getpid() % 250), mtu_(mtu) {
    removeStale();
    bridge_ = "srqbr" + tag_;
    const std::string mtu_arg = " mtu " + std::to_string(mtu);
    ok_ = run("ip link add " + bridge_ + mtu_arg + " type bridge") &&
          run("ip link set " + bridge_ + " up");
    for (int i = 0; i < 3 && ok_; ++i) {
      const std::string ns = nsName(i);
      const std::string dev = "srqv" + tag_ + "n" + std::to_string(i);
      ok_ = run("ip netns add " + ns) &&
            run("ip link add " + dev + mtu_arg + " type veth peer name " + dev + "b" + mtu_arg) &&
            run("ip link set " + dev + "b master " + bridge_) &&
            run("ip link set " + dev + "b up") && run("ip link set " + dev + " netns " + ns) &&
            run("ip -n " + ns + " addr add " + address(i) + "/24 dev " + dev) &&
            run("ip -n " + ns + " link set " + dev + " up") &&
            run("ip -n " + ns + " link set lo up");
      namespaces_.push_back(ns);
      devices_.push_back(dev);
    }
    root_dev_ = "srqv" + tag_ + "r";
    ok_ = ok_ &&
          run("ip link add " + root_dev_ + mtu_arg + " type veth peer name " + root_dev_ + "b" +
              mtu_arg) &&
          run("ip link set " + root_dev_ + "b master " + bridge_) &&
          run("ip link set " + root_dev_ + "b up") &&
          run("ip addr add " + address(3) + "/24 dev " + root_dev_) &&
          run("ip link set " + root_dev_ + " up");
  }
  ~Network() {
    for (const std::string& ns : namespaces_) {
      run("ip netns del " + ns);  // takes its veth (and the peer) with it
    }
    run("ip link del " + root_dev_);
    run("ip link del " + bridge_);
  }
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;
  Network(Network&&) = delete;
  Network& operator=(Network&&) = delete;

  bool ok() const { return ok_; }
  int mtu() const { return mtu_; }
  /// 10.77.X.1..3 for the namespaces 0..2, 10.77.X.254 for this process (i = 3).
  std::string address(int i) const {
    return "10.77." + std::to_string(subnet_) + "." + (i < 3 ? std::to_string(i + 1) : "254");
  }
  std::string nsName(int i) const { return "srqmh" + tag_ + "_" + std::to_string(i); }

  /// tc netem on every link: each namespace's veth and this process's.
  bool addNetem(const std::string& spec) {
    bool ok = run("tc qdisc add dev " + root_dev_ + " root netem " + spec);
    for (std::size_t i = 0; i < namespaces_.size(); ++i) {
      ok = ok && run("ip netns exec " + namespaces_[i] + " tc qdisc add dev " + devices_[i] +
                     " root netem " + spec);
    }
    return ok;
  }
  void removeNetem() {
    run("tc qdisc del dev " + root_dev_ + " root");
    for (std::size_t i = 0; i < namespaces_.size(); ++i) {
      run("ip netns exec " + namespaces_[i] + " tc qdisc del dev " + devices_[i] + " root");
    }
  }

 private:
  /// Namespaces of earlier runs of this test whose process is gone (killed by a timeout).
  static void removeStale() {
    const std::filesystem::path dir("/run/netns");
    if (!std::filesystem::is_directory(dir)) {
      return;
    }
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("srqmh", 0) != 0) {
        continue;
      }
      const std::string pid = name.substr(5, name.find('_') - 5);
      bool alive = false;
      for (const auto& p : std::filesystem::directory_iterator("/proc")) {
        const std::string n = p.path().filename().string();
        if (std::all_of(n.begin(), n.end(), ::isdigit) &&
            std::to_string(std::stol(n) % 100000) == pid) {
          alive = true;
          break;
        }
      }
      if (!alive) {
        run("ip netns del " + name);
        run("ip link del srqbr" + pid);
        run("ip link del srqv" + pid + "r");
      }
    }
  }

  std::string tag_;
  int subnet_;
  int mtu_;
  bool ok_ = false;
  std::string bridge_, root_dev_;
  std::vector<std::string> namespaces_, devices_;
};

/// Why this machine cannot run the test, or nullopt.
std::optional<std::string> cannotRun() {
  if (::geteuid() != 0) {
    return "not root: creating network namespaces needs CAP_NET_ADMIN";
  }
  const std::string probe = "srqmhprobe" + std::to_string(::getpid());
  if (!run("ip netns add " + probe)) {
    return "`ip netns add` fails here (no network namespaces)";
  }
  const bool veth = run("ip -n " + probe + " link add srqprobe0 type veth peer name srqprobe1");
  run("ip netns del " + probe);
  if (!veth) {
    return "cannot create veth pairs";
  }
  if (!run("ip link add srqbrprobe type bridge")) {
    return "cannot create a bridge";
  }
  run("ip link del srqbrprobe");
  return std::nullopt;
}

/// Whether the kernel has tc netem (a kernel without sch_netem, e.g. a VM without modules, has
/// not; the lossy case then injects the loss in Cyclone instead).
bool netemAvailable() {
  const std::string probe = "srqmhprobe" + std::to_string(::getpid());
  run("ip netns add " + probe);
  const bool ok =
      run("ip -n " + probe + " link add srqprobe0 type veth peer name srqprobe1") &&
      run("ip netns exec " + probe + " tc qdisc add dev srqprobe0 root netem delay 1ms loss 1%");
  run("ip netns del " + probe);
  return ok;
}

/// A Cyclone config bound to `address`, unicast discovery to the four addresses of the network.
/// `loss_permille` > 0: Cyclone drops that share of every datagram it sends
/// (Internal/Test/XmitLossiness), the loss of tc netem without the kernel's help.
std::string writeCycloneConfig(const std::string& path, const std::string& address,
                               const Network& net, int loss_permille = 0) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\">\n"
      << "  <General><Interfaces><NetworkInterface address=\"" << address << "\"/></Interfaces>\n"
      << "    <AllowMulticast>false</AllowMulticast>\n"
      // Datagrams that fit the links' MTU, so none needs IP fragmentation (a lost IP fragment
      // loses the whole datagram): the IP and UDP headers (28 B) and RTPS' own (up to ~112 B
      // around a fragment) come off (MTU 1500: 1456 B messages of 1344 B fragments).
      << "    <MaxMessageSize>" << net.mtu() - 44 << "B</MaxMessageSize><FragmentSize>"
      << net.mtu() - 156 << "B</FragmentSize>\n"
      << "  </General>\n"
      << "  <Discovery><ParticipantIndex>auto</ParticipantIndex>"
      << "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers>";
  for (int i = 0; i < 4; ++i) {
    out << "<Peer address=\"" << net.address(i) << "\"/>";
  }
  out << "</Peers></Discovery>\n"
      << R"(  <Internal><SocketReceiveBufferSize min="default" max="8MB"/>)"
      << "<Watermarks><WhcHigh>8MB</WhcHigh></Watermarks>"
      // Repair a lost fragment within ~10-20 ms instead of Cyclone's 100 ms defaults (a cloud is
      // ~1200 datagrams: at 5 % loss every cloud needs repairs).
      << "<NackDelay>10ms</NackDelay><HeartbeatInterval>20ms</HeartbeatInterval>";
  if (loss_permille > 0) {
    out << "<Test><XmitLossiness>" << loss_permille << "</XmitLossiness></Test>";
  }
  out << "</Internal>\n"
      << "</Domain></CycloneDDS>\n";
  return "file://" + path;
}

/// What this process receives: limits, profiles, the replay's ego states (their source
/// timestamp is the replay's write time, the start of the latency) and the status.
class Collector {
 public:
  Collector(std::uint32_t domain, const std::string& partition)
      : p_(domain),
        t_limits_(p_, topics::kSpeedLimits),
        t_profile_(p_, topics::kSpeedProfile),
        t_ego_(p_, topics::kEgoState),
        t_status_(p_, topics::kStatus),
        r_limits_(p_, t_limits_, topics::qosFor(topics::kSpeedLimits, 10, partition)),
        r_profile_(p_, t_profile_, topics::qosFor(topics::kSpeedProfile, 10, partition)),
        r_ego_(p_, t_ego_, topics::sensorInputQos(100, partition, true)),
        r_status_(p_, t_status_, topics::qosFor(topics::kStatus, 10, partition)),
        ws_(p_) {
    ws_.attach(r_limits_);
    ws_.attach(r_profile_);
    ws_.attach(r_ego_);
    ws_.attach(r_status_);
  }
  void spinOnce() {
    ws_.wait(50ms);
    const double now = wallNow();
    r_limits_.take([&](const msg::SpeedLimits& m, const SampleInfo&) {
      limit_stamps.push_back(toSeconds(m.header.stamp));
    });
    r_profile_.take([&](const msg::SpeedProfile& m, const SampleInfo&) {
      profiles.push_back({toSeconds(m.header.stamp), now, fromSpeedProfile(m)});
    });
    r_ego_.take([&](const msg::EgoState& m, const SampleInfo& info) {
      ego_written_s[key(toSeconds(m.header.stamp))] =
          1e-9 * static_cast<double>(info.source_timestamp_ns);
    });
    r_status_.take([&](const msg::ServiceStatus& m, const SampleInfo&) {
      status[m.node] = {m.received, m.rejected, m.published, m.failed};
    });
  }
  bool spinUntil(const std::function<bool()>& pred, std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (!pred() && Clock::now() < deadline) {
      spinOnce();
    }
    return pred();
  }
  static std::int64_t key(double stamp_s) { return std::llround(stamp_s * 1e6); }

  struct Profile {
    double stamp_s;
    double received_wall_s;
    planning::SpeedProfile profile;
  };
  struct Status {
    std::uint64_t received, rejected, published, failed;
  };
  std::vector<double> limit_stamps;
  std::vector<Profile> profiles;
  std::map<std::int64_t, double> ego_written_s;
  std::map<std::string, Status> status;

 private:
  Participant p_;
  Topic<msg::SpeedLimits> t_limits_;
  Topic<msg::SpeedProfile> t_profile_;
  Topic<msg::EgoState> t_ego_;
  Topic<msg::ServiceStatus> t_status_;
  Reader<msg::SpeedLimits> r_limits_;
  Reader<msg::SpeedProfile> r_profile_;
  Reader<msg::EgoState> r_ego_;
  Reader<msg::ServiceStatus> r_status_;
  WaitSet ws_;
};

/// The replay's stamp of frame k (srq-replay: recording stamps shifted by whole spans per loop).
double replayStamp(const services::Recording& rec, std::size_t k) {
  const std::size_t n = rec.frames.size();
  const double span = rec.frames.back().stamp_s - rec.frames.front().stamp_s;
  const double shift = span + (n > 1 ? span / static_cast<double>(n - 1) : 1.0 / kRateHz);
  const std::size_t loop = k / n;
  return rec.frames[k % n].stamp_s + shift * static_cast<double>(loop);
}

/// The offline pipeline's profiles for the first `frames` replayed frames, fed as the services
/// receive them (through the DDS conversions), keyed by stamp.
std::map<std::int64_t, planning::SpeedProfile> offlineProfiles(const services::ServiceConfig& cfg,
                                                               std::size_t frames) {
  const services::Recording rec = services::loadRecording(kRecording);
  services::FramePipeline pipeline(cfg.srq, services::loadSceneLaneMap(cfg.scene->lane_map),
                                   cfg.scene->route);
  std::vector<srq::PointCloud> clouds;
  for (const services::RecordingFrame& f : rec.frames) {
    clouds.push_back(f.loadCloud());
  }
  std::map<std::int64_t, planning::SpeedProfile> out;
  for (std::size_t k = 0; k < frames; ++k) {
    const services::RecordingFrame& f = rec.frames[k % rec.frames.size()];
    const double stamp = replayStamp(rec, k);
    PointCloud2Message cm = toPointCloud2(clouds[k % clouds.size()], {stamp, "base_link"});
    StampedEgoState ego;
    ego.stamp_s = stamp;
    ego.pose_map = f.ego_pose_map;
    ego.speed_mps = f.speed_mps;
    ego.accel_mps2 = f.accel_mps2;
    EgoStateMessage em = toEgoStateMessage(ego, "map");
    out[Collector::key(stamp)] = pipeline
                                     .process(makeFrameInput(*cfg.scene, fromPointCloud2(cm.view()),
                                                             fromEgoState(em.view())))
                                     .profile;
  }
  return out;
}

class Multihost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const auto why = cannotRun()) {
      GTEST_SKIP() << "multihost test skipped: " << *why;
    }
    const char* env = std::getenv("SRQ_MULTIHOST_FRAMES");
    frames_ = env != nullptr ? static_cast<std::size_t>(std::stoul(env)) : 100;
    // Jumbo frames by default, as a lidar network between computers is set up (a 1.6 MB cloud
    // in ~190 datagrams instead of ~1200); SRQ_MULTIHOST_MTU=1500 for plain Ethernet.
    const char* mtu = std::getenv("SRQ_MULTIHOST_MTU");
    net_ = std::make_unique<Network>(mtu != nullptr ? std::stoi(mtu) : 9000);
    ASSERT_TRUE(net_->ok()) << "could not create the namespaces, veths and bridge";
    dir_ = (std::filesystem::temp_directory_path() /
            ("srq_dds_multihost_" + std::to_string(::getpid())))
               .string();
    std::filesystem::create_directories(dir_);
    writeCycloneConfigs(0);
    // This process: before its first participant (Cyclone reads CYCLONEDDS_URI then).
    setenv("CYCLONEDDS_URI", uris_[3].c_str(), 1);
  }
  void TearDown() override {
    if (!HasFailure() && !dir_.empty()) {
      std::filesystem::remove_all(dir_);
    }
  }

  void writeCycloneConfigs(int loss_permille) {
    uris_.clear();
    for (int i = 0; i < 4; ++i) {
      uris_.push_back(writeCycloneConfig(dir_ + "/cyclone" + std::to_string(i) + ".xml",
                                         net_->address(i), *net_, loss_permille));
    }
  }

  std::string writeServiceConfig(const std::string& name, const std::string& sensor_reliability) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << "srq_config: " << kSrqYaml << "\n"
                        << "dds:\n  domain_id: " << domain_ << "\n  partition: " << partition_
                        << "\n  ego_wait_s: 5.0\n  status_period_s: 0.5\n"
                        // Room for a loaded shared machine (2 cores, other builds): a second of
                        // backlog would overflow the default KEEP_LAST 10 reader history and make
                        // the limits stale at the planner (max_lag_s 1); the test checks delivery,
                        // not speed.
                        << "  history_depth: 50\n  max_lag_s: 5.0\n"
                        << "  publish_heatmap: false\n  publish_grid_map: false\n"
                        << "  sensor_reliability: " << sensor_reliability << "\n"
                        << "scene:\n  recording: " << kRecording << "\n";
    return path;
  }
  std::unique_ptr<ChildProcess> startIn(int ns, const std::string& bin,
                                        const std::vector<std::string>& args,
                                        const std::string& log) {
    std::vector<std::string> argv = {"/usr/bin/env",
                                     "CYCLONEDDS_URI=" + uris_[ns],
                                     "/usr/sbin/ip",
                                     "netns",
                                     "exec",
                                     net_->nsName(ns),
                                     bin};
    argv.insert(argv.end(), args.begin(), args.end());
    return std::make_unique<ChildProcess>(argv, dir_ + "/" + log);
  }

  struct CaseResult {
    std::size_t sent = 0;
    std::size_t delivered = 0;
    std::size_t delivered_at_mid_stream = 0;
    std::size_t limits = 0;  ///< rt/speed_limits messages received
    std::size_t stale = 0;   ///< limits the planner rejected as stale
    std::vector<double> latency_ms;
  };

  /// Runs one case. `mid_stream` is called once, when the profiles of a third of the frames have
  /// arrived (the restart case kills and restarts the perception service there).
  CaseResult runCase(const std::string& name, const std::string& sensor_reliability,
                     const std::function<void(std::unique_ptr<ChildProcess>&, const std::string&)>&
                         mid_stream = nullptr) {
    partition_ = "srq_multihost_" + name;
    const std::string config = writeServiceConfig(name + ".yaml", sensor_reliability);
    Collector out(domain_, partition_);
    auto perception =
        startIn(1, SRQ_PERCEPTION_BIN, {"--config", config}, name + "_perception.log");
    auto planner = startIn(2, SRQ_PLANNER_BIN, {"--config", config}, name + "_planner.log");
    EXPECT_TRUE(out.spinUntil(
        [&] { return out.status.contains("srq_perception") && out.status.contains("srq_planner"); },
        120s))
        << perception->log() << planner->log();
    auto replay =
        startIn(0, SRQ_REPLAY_BIN,
                {"--recording", kRecording, "--rate", std::to_string(kRateHz), "--loops",
                 std::to_string((frames_ + 1) / 2), "--domain-id", std::to_string(domain_),
                 "--partition", partition_, "--wait-readers", "1", "--wait-timeout", "120",
                 // writer history covering a second of repairs at 10 Hz (KEEP_LAST drops the
                 // oldest unacknowledged sample beyond it)
                 "--depth", "30"},
                name + "_replay.log");
    bool restarted = false;
    std::size_t at_mid_stream = 0;
    double mid_stream_stamp_s = 0.0;  // newest stamp out of the pipeline when mid_stream ran
    const auto deadline =
        Clock::now() + std::chrono::seconds(120) +
        std::chrono::seconds(static_cast<int>(static_cast<double>(frames_) / kRateHz) * 3);
    while (Clock::now() < deadline && replay->running()) {
      out.spinOnce();
      if (mid_stream && !restarted && out.profiles.size() >= frames_ / 3) {
        at_mid_stream = out.profiles.size();
        mid_stream_stamp_s = out.profiles.back().stamp_s;
        if (!out.limit_stamps.empty()) {
          mid_stream_stamp_s = std::max(mid_stream_stamp_s, out.limit_stamps.back());
        }
        mid_stream(perception, config);
        restarted = true;
      }
    }
    EXPECT_TRUE(replay->waitExit(30s)) << replay->log();
    EXPECT_EQ(replay->exitStatus(), 0) << replay->log();
    // The tail: every limits message the perception service published (its status says how
    // many) is planned or rejected (the planner's status says how many).
    out.spinUntil(
        [&] {
          const auto p = out.status.find("srq_perception");
          const auto q = out.status.find("srq_planner");
          return p != out.status.end() && q != out.status.end() &&
                 out.limit_stamps.size() == p->second.published &&
                 out.profiles.size() + q->second.rejected >= out.limit_stamps.size();
        },
        60s);
    out.spinUntil([] { return false; }, 2s);  // anything late or duplicated would show now

    CaseResult r;
    r.sent = frames_;
    r.delivered = out.profiles.size();
    r.delivered_at_mid_stream = at_mid_stream;
    // Reliable outputs complete and in order: limits and profiles strictly increasing, as many
    // limits as the (last) perception service published, every profile that of a limits message,
    // and every limits message without a profile one that the planner rejected as stale (its
    // stamp more than max_lag_s behind the newest ego state; logged and counted), none lost.
    for (std::size_t i = 1; i < out.profiles.size(); ++i) {
      EXPECT_LT(out.profiles[i - 1].stamp_s, out.profiles[i].stamp_s) << "profile " << i;
    }
    for (std::size_t i = 1; i < out.limit_stamps.size(); ++i) {
      EXPECT_LT(out.limit_stamps[i - 1], out.limit_stamps[i]) << "limits " << i;
    }
    std::set<std::int64_t> limit_keys;
    for (const double st : out.limit_stamps) {
      limit_keys.insert(Collector::key(st));
    }
    // Exception: kill -9 of the perception service takes its last samples with it for some
    // readers and not for others, so a limits message it wrote just before it died can reach the
    // planner (a profile) and not the test's reader, or the other way round. Only frames the
    // killed process could still have held qualify: stamped at most kKilledWindowS after the
    // newest stamp out of the pipeline when it was killed (its queue is a few frames deep; the
    // restarted service needs longer than that to start and sees only later frames).
    constexpr double kKilledWindowS = 0.5;
    const auto killedFrame = [&](double stamp_s) {
      return mid_stream && stamp_s <= mid_stream_stamp_s + kKilledWindowS;
    };
    std::set<std::int64_t> profile_keys;
    std::size_t profiles_without_limits = 0;
    for (const Collector::Profile& p : out.profiles) {
      profile_keys.insert(Collector::key(p.stamp_s));
      if (!limit_keys.contains(Collector::key(p.stamp_s))) {
        EXPECT_TRUE(killedFrame(p.stamp_s)) << "profile " << p.stamp_s;
        ++profiles_without_limits;
      }
    }
    std::size_t killed_limits_without_profile = 0;
    for (const double st : out.limit_stamps) {
      killed_limits_without_profile +=
          killedFrame(st) && !profile_keys.contains(Collector::key(st)) ? 1 : 0;
    }
    const Collector::Status& planner_status = out.status["srq_planner"];
    r.limits = out.limit_stamps.size();
    r.stale = planner_status.rejected;
    const std::size_t planned_or_rejected =
        out.profiles.size() - profiles_without_limits + planner_status.rejected;
    if (mid_stream) {
      // A limits message of the killed process that only the test's reader got has neither a
      // profile nor a rejection.
      EXPECT_LE(planned_or_rejected, out.limit_stamps.size());
      EXPECT_GE(planned_or_rejected + killed_limits_without_profile, out.limit_stamps.size());
    } else {
      EXPECT_EQ(planned_or_rejected, out.limit_stamps.size());
    }
    if (!mid_stream) {
      EXPECT_EQ(out.limit_stamps.size(), out.status["srq_perception"].published);
    }
    EXPECT_EQ(out.status["srq_perception"].failed, 0U);
    EXPECT_EQ(planner_status.failed, 0U);
    for (const Collector::Profile& p : out.profiles) {
      const auto e = out.ego_written_s.find(Collector::key(p.stamp_s));
      if (e != out.ego_written_s.end()) {
        r.latency_ms.push_back(1e3 * (p.received_wall_s - e->second));
      }
    }
    profiles_ = out.profiles;
    // Nothing crashed: the services end cleanly on SIGTERM.
    EXPECT_EQ(perception->terminate(SIGTERM, 20s), 0) << perception->log();
    EXPECT_EQ(planner->terminate(SIGTERM, 20s), 0) << planner->log();
    // Count the boundary's rejection lines only (" s is stale, "), not the input monitor's stall
    // warning ("the last output is stale"); and limits that arrive before the planner has any ego
    // state (on lossy links discovery of the ego-state writer can take a second or two of
    // repairs, while perception's limits already flow) are rejected for that, also one line each.
    EXPECT_EQ(test::countOf(planner->log(), " s is stale, ") +
                  test::countOf(planner->log(), "no ego state received to plan from ("),
              planner_status.rejected)
        << planner->log();
    std::cout << "multihost " << name << ": " << frames_ << " frames at " << kRateHz
              << " Hz: limits delivered/sent " << r.limits << "/" << r.sent
              << ", profiles delivered/sent " << r.delivered << "/" << r.sent << " (" << r.stale
              << " limits stale at the planner), latency p50 " << quantile(r.latency_ms, 0.5)
              << " ms, p99 " << quantile(r.latency_ms, 0.99) << " ms (" << r.latency_ms.size()
              << " measured)" << std::endl;
    RecordProperty(name + "_delivered", std::to_string(r.delivered));
    RecordProperty(name + "_p50_ms", std::to_string(quantile(r.latency_ms, 0.5)));
    RecordProperty(name + "_p99_ms", std::to_string(quantile(r.latency_ms, 0.99)));
    return r;
  }

  std::unique_ptr<Network> net_;
  std::string dir_, partition_;
  std::vector<std::string> uris_;
  std::uint32_t domain_ = 7;  // inside this test's own network: no one else is on it
  std::size_t frames_ = 100;
  std::vector<Collector::Profile> profiles_;
};

TEST_F(Multihost, CleanLinksLossyLinksAndAPerceptionRestart) {
  // 1. Clean links: every frame, equal to offline. The sensor readers are RELIABLE here: a
  // BEST_EFFORT cloud is dropped whenever the receiving process falls behind its socket buffer,
  // which a loaded shared machine makes happen (the restart case runs the default best_effort).
  const CaseResult clean = runCase("clean", "reliable");
  EXPECT_EQ(clean.delivered, clean.sent);
  {
    const auto expected =
        offlineProfiles(services::loadServiceConfig(dir_ + "/clean.yaml"), frames_);
    std::size_t compared = 0;
    for (const Collector::Profile& p : profiles_) {
      const auto e = expected.find(Collector::key(p.stamp_s));
      ASSERT_NE(e, expected.end()) << "profile of an unknown stamp " << p.stamp_s;
      ASSERT_EQ(p.profile.v_mps.size(), e->second.v_mps.size());
      for (std::size_t k = 0; k < p.profile.v_mps.size(); ++k) {
        EXPECT_NEAR(p.profile.v_mps[k], e->second.v_mps[k], 1e-9);
        EXPECT_NEAR(p.profile.s_m[k], e->second.s_m[k], 1e-9);
      }
      ++compared;
    }
    EXPECT_EQ(compared, frames_);
  }

  // 2. 5 % loss and 20 ms delay on every link. A best-effort megabyte cloud (~1200 datagrams)
  // almost never survives 5 % loss, so the perception service reads the (reliable) replay with
  // sensor_reliability: reliable; then no frame is lost on the reliable chain either.
  // Without sch_netem in the kernel, every process's Cyclone drops 5 % of the datagrams it sends
  // (one link per datagram: the same loss), and there is no added delay.
  const bool netem = netemAvailable();
  if (netem) {
    ASSERT_TRUE(net_->addNetem("delay 20ms loss 5%"));
  } else {
    std::cout << "multihost: tc netem unavailable (kernel without sch_netem): 5 % loss by "
                 "Cyclone Internal/Test/XmitLossiness at every sender, no added delay\n";
    writeCycloneConfigs(50);
  }
  const CaseResult lossy = runCase(netem ? "netem" : "loss", "reliable");
  if (netem) {
    net_->removeNetem();
  } else {
    writeCycloneConfigs(0);
  }
  // Clouds may still be lost at the input (a service that falls behind its KEEP_LAST reader
  // history) and limits may be stale at the planner: runCase checked that each is accounted for.
  EXPECT_GT(lossy.delivered, lossy.sent / 2);

  // 3. kill -9 of the perception service a third into the stream, restarted at once.
  const CaseResult killed =
      runCase("restart", "best_effort",
              [&](std::unique_ptr<ChildProcess>& perception, const std::string& config) {
                EXPECT_EQ(perception->terminate(SIGKILL, 5s), -SIGKILL);
                perception =
                    startIn(1, SRQ_PERCEPTION_BIN, {"--config", config}, "restart_perception2.log");
              });
  EXPECT_GT(killed.delivered, killed.delivered_at_mid_stream + 10)
      << "no profiles after the restart: the planner did not resume";
}

}  // namespace
}  // namespace srq::dds

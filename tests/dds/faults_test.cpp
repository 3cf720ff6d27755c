// Sensor faults injected by srq-replay (--fault, sensor_faults.hpp) into the real chain
// srq-replay -> srq-perception-service -> srq-planner-service on loopback DDS, and what the
// services do with each (docs/sensor_faults.md): rejected and counted stamps, gaps, degenerate
// scans assessed conservatively, stalls reported as stale outputs that are never republished.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dds/service_utils.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/services/config_dds.hpp"
#include "srq/services/dds/perception_node.hpp"
#include "srq/services/dds/sensor_faults.hpp"
#include "srq/services/frame_pipeline.hpp"

namespace srq::dds {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

constexpr auto kTimeout = 120s;  // generous: the AV2 frames take ~0.1-1 s each under load
constexpr const char* kPerception = "srq_perception";
constexpr const char* kPlanner = "srq_planner";

/// One frame as the perception service receives it: the recording frame, its stamp, the edit.
struct SentFrame {
  std::size_t recording_frame = 0;
  double stamp_s = 0.0;
  CloudEdit edit = CloudEdit::kNone;
};

/// The stamps srq-replay gives slots 0..total-1 of a looped recording (recording stamps shifted
/// by whole spans per loop, as srq_replay.cpp).
std::vector<double> slotStamps(const services::Recording& rec, std::size_t total) {
  const std::size_t n = rec.frames.size();
  const double span = rec.frames.back().stamp_s - rec.frames.front().stamp_s;
  const double shift = span + span / static_cast<double>(n - 1);
  std::vector<double> out;
  for (std::size_t k = 0; k < total; ++k) {
    const std::size_t loop = k / n;  // whole loops played before slot k (truncation intended)
    out.push_back(rec.frames[k % n].stamp_s + shift * static_cast<double>(loop));
  }
  return out;
}

/// The offline FramePipeline on these frames, fed through the DDS conversions as the services
/// receive them (the cloud edited as srq-replay edits it).
std::vector<services::FrameOutput> offline(const services::ServiceConfig& cfg,
                                           const std::vector<SentFrame>& frames) {
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  services::FramePipeline pipeline(cfg.srq, services::loadSceneLaneMap(cfg.scene->lane_map),
                                   cfg.scene->route);
  std::vector<services::FrameOutput> out;
  for (const SentFrame& s : frames) {
    const services::RecordingFrame& f = rec.frames[s.recording_frame];
    srq::PointCloud cloud = f.loadCloud();
    if (s.edit == CloudEdit::kSparse) {
      cloud = sparseCloud(cloud);
    } else if (s.edit == CloudEdit::kHalfAzimuth) {
      cloud = halfAzimuthCloud(cloud, rec.sensorOriginCloud());
    }
    out.push_back(test::processAsReceived(pipeline, *cfg.scene, cloud, f, s.stamp_s));
  }
  return out;
}

class DdsFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    test::useLoopbackConfig();
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = test::makeTestDir(name);
    partition_ = test::uniquePartition(name);
    config_ = test::writeServiceConfig(dir_, domain_, partition_);  // sensors read reliable
    cfg_ = services::loadServiceConfig(config_);
    rec_ = services::loadRecording(test::kAv2Recording);
    out_ = std::make_unique<test::OutputCollector>(domain_, partition_, 20);
  }
  void TearDown() override {
    if (!HasFailure()) {
      std::filesystem::remove_all(dir_);  // keep the logs of a failed test
    }
  }
  std::unique_ptr<ChildProcess> start(const std::string& bin, std::vector<std::string> args,
                                      const std::string& log) {
    args.insert(args.begin(), bin);
    return std::make_unique<ChildProcess>(args, dir_ + "/" + log);
  }
  std::string logs() const {
    std::string s;
    for (const auto* p : {perception_.get(), planner_.get(), replay_.get()}) {
      if (p != nullptr) {
        s += p->log();
      }
    }
    return s;
  }

  /// Starts both services, waits for their first status, then replays `loops` loops of the AV2
  /// sample at `rate` with the faults and waits for the replay to end.
  void runChain(int loops, const std::vector<std::string>& faults, const char* rate = "5") {
    perception_ = start(SRQ_PERCEPTION_BIN, {"--config", config_}, "perception.log");
    planner_ = start(SRQ_PLANNER_BIN, {"--config", config_}, "planner.log");
    ASSERT_TRUE(out_->spinUntil(
        [&] { return out_->lastStatus(kPerception) && out_->lastStatus(kPlanner); }, kTimeout))
        << logs();
    std::vector<std::string> args = {"--recording", test::kAv2Recording,
                                     "--rate",      rate,
                                     "--loops",     std::to_string(loops),
                                     "--domain-id", std::to_string(domain_),
                                     "--partition", partition_};
    for (const std::string& f : faults) {
      args.emplace_back("--fault");
      args.push_back(f);
    }
    replay_ = start(SRQ_REPLAY_BIN, args, "replay.log");
    ASSERT_TRUE(out_->spinUntil([&] { return !replay_->running(); }, kTimeout)) << logs();
    ASSERT_EQ(replay_->exitStatus(), 0) << logs();
  }

  /// Spins until the perception service has taken `received` inputs and the planner has
  /// published `profiles` profiles (the statuses say so).
  void settle(std::uint64_t received, std::uint64_t profiles) {
    ASSERT_TRUE(out_->spinUntil(
        [&] {
          const test::ReceivedStatus* p = out_->lastStatus(kPerception);
          const test::ReceivedStatus* q = out_->lastStatus(kPlanner);
          return p && q && p->received >= received && q->published >= profiles &&
                 out_->profiles.size() >= profiles;
        },
        kTimeout))
        << logs();
    out_->spinOnce(200ms);  // the last statuses of the frames
  }

  /// The services end cleanly (exit status 0) after the faults.
  void stopServices() {
    EXPECT_EQ(perception_->terminate(SIGTERM, 20s), 0) << perception_->log();
    EXPECT_EQ(planner_->terminate(SIGTERM, 20s), 0) << planner_->log();
  }

  /// The stamps of the profiles received, in arrival order.
  std::vector<double> profileStamps() const {
    std::vector<double> s;
    for (const auto& p : out_->profiles) {
      s.push_back(p.stamp_s);
    }
    return s;
  }

  template <typename V>
  static const V* byStamp(const std::vector<V>& v, double stamp) {
    for (const V& x : v) {
      if (test::sameStamp(x.stamp_s, stamp)) {
        return &x;
      }
    }
    return nullptr;
  }
  const StampedLimits* limitsAt(double stamp) const {
    for (const StampedLimits& l : out_->limits) {
      if (test::sameStamp(l.header.stamp_s, stamp)) {
        return &l;
      }
    }
    return nullptr;
  }

  std::uint32_t domain_ = test::testDomain(120, 100);
  std::string dir_, partition_, config_;
  services::ServiceConfig cfg_;
  services::Recording rec_;
  std::unique_ptr<test::OutputCollector> out_;
  std::unique_ptr<ChildProcess> perception_, planner_, replay_;
};

void expectSameStamps(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(test::sameStamp(got[i], want[i])) << i << ": " << got[i] << " vs " << want[i];
  }
}

// drop@2 of 6 frames: the cloud is lost (its ego state arrives). Both services count one gap in
// their main input (the stamps jump two periods) and say so; nothing is rejected, every other
// frame gets its limits and profile, none is made up for the lost one.
TEST_F(DdsFaults, DroppedFrameIsCountedAsAGap) {
  ASSERT_NO_FATAL_FAILURE(runChain(3, {"drop@2"}));
  const std::vector<double> slot = slotStamps(rec_, 6);
  ASSERT_NO_FATAL_FAILURE(settle(6 + 5, 5));
  expectSameStamps(profileStamps(), {slot[0], slot[1], slot[3], slot[4], slot[5]});
  const test::ReceivedStatus* p = out_->lastStatus(kPerception);
  EXPECT_EQ(p->received, 11U);
  EXPECT_EQ(p->rejected, 0U) << p->last_rejection;
  EXPECT_EQ(p->published, 5U);
  EXPECT_EQ(p->input_gaps, 1U);
  // last_fault is the latest fault: on a slow (sanitizer) build a frame can take over max_lag_s,
  // and the stall it reports then comes after the gap.
  if (p->stalls == 0) {
    EXPECT_NE(p->last_fault.find("gap on rt/points"), std::string::npos) << p->last_fault;
    EXPECT_NE(p->last_fault.find("about 1 frame(s) lost"), std::string::npos) << p->last_fault;
  }
  const test::ReceivedStatus* q = out_->lastStatus(kPlanner);
  EXPECT_EQ(q->input_gaps, 1U);
  if (q->stalls == 0) {
    EXPECT_NE(q->last_fault.find("gap on rt/speed_limits"), std::string::npos) << q->last_fault;
  }
  stopServices();
}

// duplicate@1 of 4 frames: the second copy of the ego state and of the cloud is rejected by the
// stamp gate ("out of order or duplicate") and counted; the frame is processed once.
TEST_F(DdsFaults, DuplicatedStampIsRejectedAndCounted) {
  ASSERT_NO_FATAL_FAILURE(runChain(2, {"duplicate@1"}));
  const std::vector<double> slot = slotStamps(rec_, 4);
  ASSERT_NO_FATAL_FAILURE(settle(10, 4));
  expectSameStamps(profileStamps(), slot);
  const test::ReceivedStatus* p = out_->lastStatus(kPerception);
  EXPECT_EQ(p->received, 10U);  // 5 ego states, 5 clouds
  EXPECT_EQ(p->rejected, 2U);
  EXPECT_EQ(p->published, 4U);
  EXPECT_NE(p->last_rejection.find("out of order or duplicate"), std::string::npos)
      << p->last_rejection;
  EXPECT_EQ(p->input_gaps, 0U) << p->last_fault;
  const test::ReceivedStatus* q = out_->lastStatus(kPlanner);
  EXPECT_EQ(q->rejected, 1U);  // the ego state copy
  EXPECT_EQ(q->published, 4U);
  stopServices();
}

// swap@2 of 6 frames: frame 3 goes out before frame 2. Frame 2's ego state and cloud come after a
// newer stamp: both are rejected and counted, frame 2 gets no output, and the outputs stay in
// stamp order (frame 2 shows as a gap in the accepted stamps).
TEST_F(DdsFaults, OutOfOrderStampIsRejectedAndCounted) {
  ASSERT_NO_FATAL_FAILURE(runChain(3, {"swap@2"}));
  const std::vector<double> slot = slotStamps(rec_, 6);
  ASSERT_NO_FATAL_FAILURE(settle(12, 5));
  out_->spinOnce(500ms);
  expectSameStamps(profileStamps(), {slot[0], slot[1], slot[3], slot[4], slot[5]});
  EXPECT_EQ(limitsAt(slot[2]), nullptr);
  const test::ReceivedStatus* p = out_->lastStatus(kPerception);
  EXPECT_EQ(p->received, 12U);
  EXPECT_EQ(p->rejected, 2U);
  EXPECT_EQ(p->published, 5U);
  EXPECT_NE(p->last_rejection.find("is not after the previous"), std::string::npos)
      << p->last_rejection;
  EXPECT_EQ(p->input_gaps, 1U) << p->last_fault;
  const test::ReceivedStatus* q = out_->lastStatus(kPlanner);
  EXPECT_EQ(q->rejected, 1U);  // frame 2's ego state
  EXPECT_EQ(q->published, 5U);
  stopServices();
}

// sparse@2 of 4 frames: a cloud of 10 points is a degenerate scan. The frame is assessed with
// every cell OCCLUDED but the sensor's (absence of returns is never visibility), which here also
// fails the registration check (no lane near the ego is observed), so its limit is the stop; the
// status counts it and says why. The outputs equal the offline pipeline's on the same inputs.
TEST_F(DdsFaults, SparseCloudIsDegenerateAndConservative) {
  ASSERT_NO_FATAL_FAILURE(runChain(2, {"sparse@2"}));
  const std::vector<double> slot = slotStamps(rec_, 4);
  ASSERT_NO_FATAL_FAILURE(settle(8, 4));
  // The grids come from the publisher thread, after the limits: wait for both frames' grids.
  ASSERT_TRUE(out_->spinUntil(
      [&] {
        return byStamp(out_->visibility, slot[2]) != nullptr &&
               byStamp(out_->visibility, slot[3]) != nullptr;
      },
      30s));
  const std::vector<services::FrameOutput> faulty =
      offline(cfg_, {{0, slot[0]}, {1, slot[1]}, {0, slot[2], CloudEdit::kSparse}, {1, slot[3]}});
  const std::vector<services::FrameOutput> clean =
      offline(cfg_, {{0, slot[0]}, {1, slot[1]}, {0, slot[2]}, {1, slot[3]}});
  ASSERT_TRUE(faulty[2].scan_degenerate);
  ASSERT_FALSE(clean[2].scan_degenerate);

  const test::ReceivedStatus* p = out_->lastStatus(kPerception);
  EXPECT_EQ(p->degenerate, 1U);
  EXPECT_EQ(p->misregistered, faulty[2].misregistered() ? 1U : 0U);
  if (p->stalls == 0) {  // a slow frame's stall report would replace it
    EXPECT_NE(p->last_fault.find("degenerate scan (10 points"), std::string::npos) << p->last_fault;
  }

  const test::ReceivedGrid* vis = byStamp(out_->visibility, slot[2]);
  EXPECT_EQ(vis->grid.cells, faulty[2].visibility.cells);
  EXPECT_LE(vis->grid.count(CellState::kVisible), 1U) << "only the sensor's cell";
  const StampedLimits* lim = limitsAt(slot[2]);
  ASSERT_NE(lim, nullptr);
  // Conservative: nowhere on the route ahead faster than the same frame with its full cloud.
  for (double ds = 0.0; ds <= 60.0; ds += 0.5) {
    const double s = lim->ego_s_m + ds;
    EXPECT_DOUBLE_EQ(lim->limits.vLimitAt(s), faulty[2].limits.vLimitAt(s)) << s;
    EXPECT_LE(lim->limits.vLimitAt(s), clean[2].limits.vLimitAt(s) + 1e-9) << s;
  }
  const test::ReceivedProfile* prof = byStamp(out_->profiles, slot[2]);
  ASSERT_NE(prof, nullptr);
  ASSERT_FALSE(prof->profile.v_mps.empty());
  EXPECT_NEAR(prof->profile.v_mps.back(), 0.0, 1e-6) << "the profile of a stop limit stops";
  // The next full cloud is assessed normally again.
  EXPECT_EQ(byStamp(out_->visibility, slot[3])->grid.cells, faulty[3].visibility.cells);
  stopServices();
}

// half@2 of 4 frames: the cloud loses the azimuths [0, 180) deg about the sensor (its left).
// The dark half stays OCCLUDED: no VISIBLE cell lies left of the sensor beyond the ego body, fewer
// cells are VISIBLE than with the full cloud, and the limits are nowhere above the full cloud's.
// (Not a subset of the full cloud's VISIBLE cells: the local ground comes from the scan's own
// ground returns, so the lit half's cells can differ either way.) The outputs equal the offline
// pipeline's on the same inputs.
TEST_F(DdsFaults, HalfCloudLeavesItsDarkSideOccluded) {
  ASSERT_NO_FATAL_FAILURE(runChain(2, {"half@2"}));
  const std::vector<double> slot = slotStamps(rec_, 4);
  ASSERT_NO_FATAL_FAILURE(settle(8, 4));
  ASSERT_TRUE(out_->spinUntil([&] { return byStamp(out_->visibility, slot[2]) != nullptr; }, 30s));
  const std::vector<services::FrameOutput> faulty = offline(
      cfg_, {{0, slot[0]}, {1, slot[1]}, {0, slot[2], CloudEdit::kHalfAzimuth}, {1, slot[3]}});
  const std::vector<services::FrameOutput> clean =
      offline(cfg_, {{0, slot[0]}, {1, slot[1]}, {0, slot[2]}, {1, slot[3]}});

  const test::ReceivedStatus* p = out_->lastStatus(kPerception);
  EXPECT_EQ(p->degenerate, faulty[2].scan_degenerate ? 1U : 0U);
  const test::ReceivedGrid* vis = byStamp(out_->visibility, slot[2]);
  ASSERT_EQ(vis->grid.cells, faulty[2].visibility.cells);
  const VisibilityGrid& full = clean[2].visibility;
  ASSERT_EQ(full.geometry.width, vis->grid.geometry.width);
  // Left of the sensor: y > 0.5 m in the ego frame (the cloud's; half a metre for the cells a
  // beam just right of the axis touches), outside the ego box (+-2.7 m x +-1.1 m, VISIBLE).
  const Eigen::Isometry3d ego_map = rec_.frames[0].ego_pose_map;
  const Eigen::Vector3d sensor_ego = rec_.sensorOriginCloud();
  const double sensor_z_map = (ego_map * sensor_ego).z();  // city frames are not level
  std::size_t visible = 0;
  std::size_t dark_visible = 0;
  for (int y = 0; y < vis->grid.geometry.height; ++y) {
    for (int x = 0; x < vis->grid.geometry.width; ++x) {
      const CellIndex c(x, y);
      if (vis->grid.at(c) != CellState::kVisible) {
        continue;
      }
      ++visible;
      const Position2d m = vis->grid.geometry.cellCenter(c);
      const Eigen::Vector3d e = ego_map.inverse() * Eigen::Vector3d(m.x(), m.y(), sensor_z_map);
      const Eigen::Vector2d d(e.x() - sensor_ego.x(), e.y() - sensor_ego.y());
      const bool in_ego_box = std::abs(d.x()) <= 2.8 && std::abs(d.y()) <= 1.2;
      if (d.y() > 0.5 && !in_ego_box) {
        ++dark_visible;
      }
    }
  }
  EXPECT_GT(visible, 0U) << "the lit half is seen";
  EXPECT_EQ(dark_visible, 0U) << "of " << visible << " visible cells";
  EXPECT_LT(visible, full.count(CellState::kVisible));
  const StampedLimits* lim = limitsAt(slot[2]);
  ASSERT_NE(lim, nullptr);
  for (double ds = 0.0; ds <= 60.0; ds += 0.5) {
    const double s = lim->ego_s_m + ds;
    EXPECT_DOUBLE_EQ(lim->limits.vLimitAt(s), faulty[2].limits.vLimitAt(s)) << s;
    EXPECT_LE(lim->limits.vLimitAt(s), clean[2].limits.vLimitAt(s) + 1e-9) << s;
  }
  stopServices();
}

// stall@2:2 of 4 frames: nothing for 2 s (more than max_lag_s, 1 s). Both services report the
// stall on rt/srq/status (stale, a stall counted, the reason); the planner publishes nothing in
// it (no old profile is republished as new), and when frames come again it plans them and the
// status is fresh again. Every frame gets exactly one profile, in stamp order.
TEST_F(DdsFaults, StallIsReportedStaleAndNothingIsRepublished) {
#ifdef SRQ_SANITIZED
  // Under the sanitizers an AV2 frame alone can take longer than max_lag_s, so stale and fresh
  // statuses no longer separate the injected stall from the processing time.
  GTEST_SKIP() << "timing-defined: runs in the plain and Clang builds";
#endif
  ASSERT_NO_FATAL_FAILURE(runChain(2, {"stall@2:2"}));
  const std::vector<double> slot = slotStamps(rec_, 4);
  ASSERT_NO_FATAL_FAILURE(settle(8, 4));
  out_->spinOnce(300ms);
  expectSameStamps(profileStamps(), slot);

  for (const char* node : {kPerception, kPlanner}) {
    SCOPED_TRACE(node);
    // A stale status, then a fresh one that has published more: the stall and the recovery.
    const test::ReceivedStatus* stale = nullptr;
    const test::ReceivedStatus* fresh_after = nullptr;
    for (const test::ReceivedStatus& s : out_->status) {
      if (s.node != node) {
        continue;
      }
      if (s.stale && stale == nullptr) {
        stale = &s;
        EXPECT_GE(s.stalls, 1U);
        EXPECT_GT(s.input_age_s, 1.0);
        EXPECT_NE(s.last_fault.find("stall: no rt/"), std::string::npos) << s.last_fault;
        EXPECT_NE(s.last_fault.find("the last output is stale"), std::string::npos);
      } else if (stale != nullptr && !s.stale && s.published > stale->published) {
        fresh_after = &s;
        break;
      }
    }
    ASSERT_NE(stale, nullptr) << logs();
    ASSERT_NE(fresh_after, nullptr) << logs();
    EXPECT_LT(fresh_after->input_age_s, 1.0);
  }
  stopServices();
}

}  // namespace
}  // namespace srq::dds

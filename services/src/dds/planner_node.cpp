#include "srq/services/dds/planner_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>

#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/ego_history.hpp"
#include "srq/services/dds/ego_input.hpp"
#include "srq/services/dds/input_monitor.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/dds/writer.hpp"

namespace srq::dds {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kNode = "srq_planner";

double wallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

planning::PlannerState plannerStart(double ego_s_m, const StampedEgoState& ego,
                                    const planning::PlannerOptions& options) {
  // The same rule as FramePipeline's plan, so both services plan from the same start.
  return planning::startFromMeasured(ego_s_m, ego.speed_mps, ego.accel_mps2, options);
}

struct PlannerNode::Impl {
  explicit Impl(const services::ServiceConfig& c)
      : cfg(c),
        participant(c.dds.domain_id),
        t_limits(participant, topics::kSpeedLimits),
        t_profile(participant, topics::kSpeedProfile),
        t_status(participant, topics::kStatus),
        r_limits(participant, t_limits, qos(topics::kSpeedLimits)),
        ego_in(participant, c.dds),
        w_profile(participant, t_profile, qos(topics::kSpeedProfile)),
        w_status(participant, t_status, qos(topics::kStatus)),
        waitset(participant),
        guard(kNode),
        gate(StampGateOptions{c.dds.max_lag_s}),
        monitor(topics::kSpeedLimits, InputMonitorOptions{.stall_s = c.dds.max_lag_s}) {
    waitset.attach(r_limits);
    ego_in.attachTo(waitset);
  }

  Qos qos(const char* topic) const {
    return topics::qosFor(topic, cfg.dds.history_depth, cfg.dds.partition);
  }

  void takeInputs() {
    ego_in.take(guard, [&](const StampedEgoState& e) {
      gate.admit(ego_in.topic(), e.stamp_s);
      egos.push(e);
    });
    r_limits.take([&](const msg::SpeedLimits& m, const SampleInfo&) {
      guard.accept(topics::kSpeedLimits, [&] {
        StampedLimits l = fromSpeedLimits(m);
        gate.admit(topics::kSpeedLimits, l.header.stamp_s);
        noteInput(kNode, monitor, l.header.stamp_s);
        queue.push_back({std::move(l), Clock::now()});
      });
    });
  }

  const StampedEgoState* egoFor(double stamp) const {
    const StampedEgoState* best = egos.nearest(stamp);
    if (best != nullptr && std::abs(best->stamp_s - stamp) <= cfg.dds.ego_match_s) {
      return best;
    }
    return egos.newest();  // no match: the newest state
  }

  /// Plans the queued limits in order; a head without any ego state waits (bounded).
  void planReady() {
    while (!queue.empty()) {
      const double stamp = queue.front().limits.header.stamp_s;
      const StampedEgoState* ego = egoFor(stamp);
      if (ego == nullptr) {
        if (Clock::now() - queue.front().arrived <=
            std::chrono::duration<double>(cfg.dds.ego_wait_s)) {
          return;
        }
        guard.reject(topics::kSpeedLimits, "header.stamp: no ego state received to plan from (" +
                                               std::to_string(stamp) + ")");
        queue.pop_front();
        status_dirty = true;
        continue;
      }
      const StampedLimits limits = std::move(queue.front().limits);
      queue.pop_front();
      plan(limits, *ego);
    }
  }

  void plan(const StampedLimits& limits, const StampedEgoState& ego) {
    const double stamp = limits.header.stamp_s;
    try {
      const auto t0 = Clock::now();
      const planning::PlannerState start = plannerStart(limits.ego_s_m, ego, cfg.srq.planner);
      const planning::SpeedProfile profile = planning::planSpeedProfile(
          limits.limits, start, cfg.srq.planner.v_ref_mps, cfg.srq.planner);
      SpeedProfileMessage m = toSpeedProfile(profile, {stamp, "map"});
      w_profile.write(m.view());
      guard.countPublished();
      spdlog::info("{}: profile {:.6f}: v {:.2f} -> {:.2f} m/s over {:.1f} m, {} ({:.1f} ms)",
                   kNode, stamp, profile.v_mps.empty() ? 0.0 : profile.v_mps.front(),
                   profile.v_mps.empty() ? 0.0 : profile.v_mps.back(),
                   profile.s_m.empty() ? 0.0 : profile.s_m.back() - profile.s_m.front(),
                   planning::toString(profile.summary.status),
                   std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (!profile.summary.usable) {
        spdlog::warn("{}: profile {:.6f} is not usable: {} ({})", kNode, stamp,
                     planning::toString(profile.summary.status), profile.summary.termination);
      }
    } catch (const std::exception& e) {
      guard.countFailure();
      spdlog::error("{}: limits {:.6f}: planning failed: {}", kNode, stamp, e.what());
    }
    status_dirty = true;
  }

  void publishStatus() {
    ServiceStatusMessage s;
    s.header = {wallNow(), ""};
    s.node = kNode;
    s.received = guard.received();
    s.rejected = guard.rejected();
    s.published = guard.published();
    s.failed = guard.failed();
    s.last_rejection = guard.lastRejection();
    fillInputStatus(s, monitor);
    w_status.write(s.view());
    last_status = Clock::now();
    status_dirty = false;
  }

  services::ServiceConfig cfg;
  Participant participant;
  Topic<msg::SpeedLimits> t_limits;
  Topic<msg::SpeedProfile> t_profile;
  Topic<msg::ServiceStatus> t_status;
  Reader<msg::SpeedLimits> r_limits;
  EgoInput ego_in;
  Writer<msg::SpeedProfile> w_profile;
  Writer<msg::ServiceStatus> w_status;
  WaitSet waitset;
  BoundaryGuard guard;
  StampGate gate;
  InputMonitor monitor;  // rt/speed_limits: gaps and stalls (a stalled perception)
  EgoHistory egos;
  struct Queued {
    StampedLimits limits;
    Clock::time_point arrived;
  };
  std::deque<Queued> queue;
  Clock::time_point last_status{};
  bool status_dirty = true;
};

PlannerNode::PlannerNode(const services::ServiceConfig& config)
    : impl_(std::make_unique<Impl>(config)) {}

PlannerNode::~PlannerNode() = default;

std::uint64_t PlannerNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  spdlog::info("{}: serving {} on domain {}{}", kNode, topics::kSpeedLimits,
               s.participant.domainId(),
               s.cfg.dds.partition.empty() ? "" : ", partition " + s.cfg.dds.partition);
  s.publishStatus();
  const auto period = std::chrono::duration<double>(s.cfg.dds.status_period_s);
  while (!stop.load()) {
    s.waitset.wait(std::chrono::milliseconds(50));
    const std::uint64_t received_before = s.guard.received();
    try {
      s.takeInputs();
    } catch (const IoError& e) {
      spdlog::error("{}: {}", kNode, e.what());
    }
    if (s.guard.received() != received_before) {
      s.status_dirty = true;
    }
    // Right after the take: inputs waiting in the reader while a frame was processed are no stall.
    if (checkStall(kNode, s.monitor)) {
      s.status_dirty = true;
    }
    s.planReady();
    if (s.status_dirty || Clock::now() - s.last_status >= period) {
      try {
        s.publishStatus();
      } catch (const IoError& e) {
        spdlog::error("{}: {}", kNode, e.what());
      }
    }
  }
  spdlog::info("{}: stopping: received {}, rejected {}, published {}, failed {}", kNode,
               s.guard.received(), s.guard.rejected(), s.guard.published(), s.guard.failed());
  return s.guard.published();
}

}  // namespace srq::dds

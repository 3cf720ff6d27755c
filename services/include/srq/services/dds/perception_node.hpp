#pragma once
// The perception service's logic (srq-perception-service): rt/points + rt/ego_state in, per frame
// the FramePipeline result out as rt/speed_limits, rt/occlusion_risk (32FC1), rt/visibility
// (OccupancyGrid) and rt/occlusion_risk/heatmap (rgb8); counters on rt/srq/status. Every output
// carries the input cloud's header.stamp.
//
// Pairing: a cloud is processed with the ego state nearest its stamp within
// DdsServiceOptions::ego_match_s; it waits (in arrival order) up to ego_wait_s of wall time for
// one, then is rejected. Clouds are processed in order, each exactly once (the OctoMap fuses them
// as `srq process` does), so the outputs equal the offline pipeline's on the same inputs.
//
// Threads: the service thread takes inputs, runs the pipeline up to the speed limits and
// publishes rt/speed_limits at once (the planner's critical path); the publisher thread paints
// the risk map and sends the risk image, visibility grid and heatmap of that frame while the next
// cloud is mapped (at most 2 frames queued, then the pipeline waits: nothing is dropped). The
// service does not plan: nothing it publishes reads the profile (the planner service plans).

#include <atomic>
#include <chrono>
#include <deque>
#include <memory>

#include "srq/services/config_dds.hpp"
#include "srq/services/dds/boundary.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/frame_pipeline.hpp"

namespace srq::dds {

/// The FrameInput the service builds from a cloud and its ego state, exactly as `srq process`
/// builds it from a recording frame (Recording::cloudPoseMap, sensorOriginCloud, egoState).
services::FrameInput makeFrameInput(const services::Recording& scene, StampedCloud cloud,
                                    const StampedEgoState& ego);

class PerceptionNode {
 public:
  /// Loads the lane map, builds the pipeline and the DDS entities.
  /// @throws ConfigError if the config has no scene; the loaders' and IoError from DDS.
  explicit PerceptionNode(const services::ServiceConfig& config);
  ~PerceptionNode();
  PerceptionNode(const PerceptionNode&) = delete;
  PerceptionNode& operator=(const PerceptionNode&) = delete;
  PerceptionNode(PerceptionNode&&) = delete;  // threads hold `this`
  PerceptionNode& operator=(PerceptionNode&&) = delete;

  /// Serves until `stop` is set. Returns the number of frames published.
  std::uint64_t run(const std::atomic<bool>& stop);

  const BoundaryGuard& guard() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::dds

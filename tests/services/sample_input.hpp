#pragma once
// A recording's frames as FramePipeline inputs (cloud, poses, ego, stamp), for the services tests
// and benchmarks that run the bundled sample through the chain.

#include <cstddef>

#include "srq/services/frame_pipeline.hpp"
#include "srq/services/recording.hpp"

namespace srq::test {

/// Frame k of `rec` as FramePipeline::process takes it.
inline services::FrameInput inputOf(const services::Recording& rec, std::size_t k) {
  const services::RecordingFrame& f = rec.frames.at(k);
  services::FrameInput in;
  in.cloud = f.loadCloud();
  in.cloud_pose_map = rec.cloudPoseMap(f);
  in.sensor_origin_cloud = rec.sensorOriginCloud();
  in.ego = rec.egoState(f);
  in.stamp_s = f.stamp_s;
  return in;
}

}  // namespace srq::test

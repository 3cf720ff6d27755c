#include "srq/services/dds/ego_input.hpp"

#include "srq/services/dds/topics.hpp"

namespace srq::dds {

EgoInput::EgoInput(const Participant& participant, const services::DdsServiceOptions& options)
    : topic_(options.ego_input == "odometry" ? options.odometry.topic
                                             : std::string(topics::kEgoState)),
      frames_{options.odometry.frame_id, options.odometry.child_frame_id} {
  const Qos qos = topics::sensorInputQos(options.history_depth, options.partition,
                                         options.sensor_reliability == "reliable");
  if (options.ego_input == "odometry") {
    t_odom_ = std::make_unique<Topic<msg::Odometry>>(participant, topic_);
    r_odom_ = std::make_unique<Reader<msg::Odometry>>(participant, *t_odom_, qos);
  } else {
    t_ego_ = std::make_unique<Topic<msg::EgoState>>(participant, topic_);
    r_ego_ = std::make_unique<Reader<msg::EgoState>>(participant, *t_ego_, qos);
  }
}

EgoInput::~EgoInput() = default;

void EgoInput::take(BoundaryGuard& guard,
                    const std::function<void(const StampedEgoState&)>& on_state) {
  if (r_odom_) {
    r_odom_->take([&](const msg::Odometry& m, const SampleInfo&) {
      guard.accept(topic_, [&] { on_state(fromOdometry(m, frames_)); });
    });
  } else {
    r_ego_->take([&](const msg::EgoState& m, const SampleInfo&) {
      guard.accept(topic_, [&] { on_state(fromEgoState(m)); });
    });
  }
}

void EgoInput::attachTo(WaitSet& waitset) const {
  if (r_odom_) {
    waitset.attach(*r_odom_);
  } else {
    waitset.attach(*r_ego_);
  }
}

}  // namespace srq::dds

#pragma once
// The ego input of a service, as its config chooses (`dds.ego_input`): srq_msgs/EgoState on
// rt/ego_state, or nav_msgs/Odometry (pose + twist, frame ids checked) on the configured topic.
// Both are read as sensor inputs (topics::sensorInputQos) and arrive as StampedEgoState.

#include <functional>
#include <memory>
#include <string>

#include "srq/services/config_dds.hpp"
#include "srq/services/dds/boundary.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/waitset.hpp"

namespace srq::dds {

class EgoInput {
 public:
  /// @throws IoError naming the topic.
  EgoInput(const Participant& participant, const services::DdsServiceOptions& options);
  ~EgoInput();
  EgoInput(const EgoInput&) = delete;
  EgoInput& operator=(const EgoInput&) = delete;
  EgoInput(EgoInput&&) = delete;
  EgoInput& operator=(EgoInput&&) = delete;

  /// Takes every sample; each converts (validated) and goes to on_state inside
  /// guard.accept(topic()), so a malformed message or an on_state that throws an InputError
  /// (e.g. StampGate) is logged once, counted, and the rest are still taken.
  void take(BoundaryGuard& guard, const std::function<void(const StampedEgoState&)>& on_state);

  void attachTo(WaitSet& waitset) const;
  /// The DDS topic read (rt/ego_state or the odometry topic).
  const std::string& topic() const { return topic_; }

 private:
  std::string topic_;
  OdometryFrames frames_;
  std::unique_ptr<Topic<msg::EgoState>> t_ego_;
  std::unique_ptr<Reader<msg::EgoState>> r_ego_;
  std::unique_ptr<Topic<msg::Odometry>> t_odom_;
  std::unique_ptr<Reader<msg::Odometry>> r_odom_;
};

}  // namespace srq::dds

#pragma once
// A typed topic. T is one of the idlc-generated C message structs (srq/services/dds/types.hpp
// lists them with their type descriptors).

#include <string>
#include <utility>

#include "srq/services/dds/participant.hpp"
#include "srq/services/dds/qos.hpp"
#include "srq/services/dds/types.hpp"

namespace srq::dds {

template <typename T>
class Topic {
 public:
  /// @param name ROS 2 style DDS topic name, e.g. "rt/points".
  /// @throws IoError naming the topic if it cannot be created (e.g. same name, other type).
  Topic(const Participant& participant, std::string name, const Qos& qos = Qos::standard(1))
      : name_(std::move(name)),
        entity_(dds_create_topic(participant.handle(), &TopicTraits<T>::descriptor(), name_.c_str(),
                                 qos.get(), nullptr),
                "create topic '" + name_ + "' of type " + TopicTraits<T>::typeName()) {}

  const std::string& name() const { return name_; }
  dds_entity_t handle() const { return entity_.handle(); }

 private:
  std::string name_;
  Entity entity_;
};

}  // namespace srq::dds

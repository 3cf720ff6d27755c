#pragma once
// RAII ownership of one Cyclone DDS entity handle, and the error policy of the DDS layer: every
// failing dds_* call becomes an srq::IoError naming the entity and topic. Only the classes in
// srq/services/dds/ touch handles; service logic sees Participant, Topic, Reader, Writer, WaitSet.

#include <dds/dds.h>

#include <chrono>
#include <functional>
#include <string>
#include <utility>

#include "srq/base/errors.hpp"

namespace srq::dds {

/// @throws IoError "DDS: <what>: <Cyclone return code text>" when rc < 0; returns rc otherwise.
dds_return_t check(dds_return_t rc, const std::string& what);

/// Polls pred every 10 ms until it holds or timeout passes. @returns the last value of pred.
bool pollUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

/// A move-only owner of a dds_entity_t; deletes the entity (and its children) on destruction.
class Entity {
 public:
  Entity() = default;
  /// Takes ownership of a handle returned by a dds_create_* call.
  /// @throws IoError naming `what` if the handle is an error code.
  Entity(dds_entity_t handle, const std::string& what) : handle_(check(handle, what)) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& o) noexcept : handle_(std::exchange(o.handle_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      handle_ = std::exchange(o.handle_, 0);
    }
    return *this;
  }

  /// The raw handle, for the other classes of this layer only.
  dds_entity_t handle() const { return handle_; }
  bool valid() const { return handle_ > 0; }

 private:
  void reset() {
    if (handle_ > 0) {
      dds_delete(handle_);
    }
    handle_ = 0;
  }
  dds_entity_t handle_ = 0;
};

}  // namespace srq::dds

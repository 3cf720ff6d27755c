#include "srq/services/dds/waitset.hpp"

#include <array>

namespace srq::dds {

WaitSet::WaitSet(const Participant& participant)
    : waitset_(dds_create_waitset(participant.handle()), "create waitset"),
      guard_(dds_create_guardcondition(participant.handle()), "create guard condition") {
  attachCondition(guard_.handle(), "attach guard condition");
}

void WaitSet::attachCondition(dds_entity_t condition, const std::string& what) {
  check(dds_waitset_attach(waitset_.handle(), condition, static_cast<dds_attach_t>(condition)),
        what);
}

int WaitSet::wait(std::chrono::milliseconds timeout) {
  std::array<dds_attach_t, 16> triggered{};
  const dds_return_t n = check(dds_waitset_wait(waitset_.handle(), triggered.data(),
                                                triggered.size(), DDS_MSECS(timeout.count())),
                               "waitset wait");
  // Reset the guard so the next wait blocks again.
  bool was_set = false;
  check(dds_take_guardcondition(guard_.handle(), &was_set), "reset guard condition");
  return n;
}

void WaitSet::wake() {
  check(dds_set_guardcondition(guard_.handle(), true), "set guard condition");
}

}  // namespace srq::dds

#include "srq/services/dds/entity.hpp"

#include <thread>

namespace srq::dds {

dds_return_t check(dds_return_t rc, const std::string& what) {
  if (rc < 0) {
    throw IoError("DDS: " + what + ": " + dds_strretcode(rc));
  }
  return rc;
}

bool pollUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (pred()) {
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return pred();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace srq::dds

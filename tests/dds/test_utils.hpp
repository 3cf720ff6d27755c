#pragma once
// Shared helpers of the dds tests: loopback Cyclone config, per-process isolation.

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace srq::dds::test {

/// Points CYCLONEDDS_URI at the repo's loopback config unless the caller (scripts/test, CI)
/// already did. Call before creating the first participant.
inline void useLoopbackConfig() {
  const std::string uri =
      std::string("file://") + SRQ_SOURCE_DIR + "/services/config/cyclonedds-loopback.xml";
  setenv("CYCLONEDDS_URI", uri.c_str(), 0);
}

/// A partition name unique to this process, so parallel ctest runs never see each other's data.
inline std::string uniquePartition(const std::string& tag) {
  return "srq_test_" + tag + "_" + std::to_string(::getpid());
}

/// A DDS domain id in [first, first + span) derived from the pid: parallel test processes
/// rarely share a domain (and the partition keeps them apart when they do).
inline std::uint32_t testDomain(std::uint32_t first = 100, std::uint32_t span = 100) {
  return first + static_cast<std::uint32_t>(::getpid()) % span;
}

}  // namespace srq::dds::test

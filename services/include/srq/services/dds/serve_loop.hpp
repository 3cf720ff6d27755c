#pragma once
// The main loop both services share: wait on the inputs, take them, notice stalls, do the
// service's work, publish the status when it changed or its period passed. A template over the
// service's state so each node keeps its own state struct.

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdint>

#include "srq/base/errors.hpp"
#include "srq/services/dds/input_monitor.hpp"

namespace srq::dds {

/// Runs until `stop`. `State` provides `waitset`, `guard` (received()), `takeInputs()`,
/// `monitor`, `status_dirty`, `last_status`, `publishStatus()` and `cfg.dds.status_period_s`;
/// `work()` is called once per wake-up after the take. An IoError while taking or publishing is
/// logged and the loop goes on (a service keeps serving).
template <class State, class Work>
void serveUntilStopped(const char* node, State& s, const std::atomic<bool>& stop, Work&& work) {
  const auto period = std::chrono::duration<double>(s.cfg.dds.status_period_s);
  while (!stop.load()) {
    s.waitset.wait(std::chrono::milliseconds(50));
    const std::uint64_t received_before = s.guard.received();
    try {
      s.takeInputs();
    } catch (const IoError& e) {
      spdlog::error("{}: {}", node, e.what());
    }
    if (s.guard.received() != received_before) {
      s.status_dirty = true;
    }
    // Right after the take: inputs waiting in the reader while a frame was processed are no stall.
    if (checkStall(node, s.monitor)) {
      s.status_dirty = true;
    }
    work();
    if (s.status_dirty || std::chrono::steady_clock::now() - s.last_status >= period) {
      try {
        s.publishStatus();
      } catch (const IoError& e) {
        spdlog::error("{}: {}", node, e.what());
      }
    }
  }
}

}  // namespace srq::dds

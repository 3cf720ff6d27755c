#pragma once
// The two clocks of srq: steady time for durations (stage timings, deadlines) and wall time for
// the stamps services exchange with other hosts.

#include <chrono>

namespace srq {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds of steady time elapsed since `t0`.
inline double msSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

/// Seconds since the Unix epoch on the system (wall) clock.
inline double wallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace srq

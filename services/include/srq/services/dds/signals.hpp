#pragma once
// SIGINT / SIGTERM for the service executables: the handler only sets a flag (async-signal-safe);
// service loops wait on their WaitSet with a bounded timeout and check it, then shut down in order
// (entities deleted by RAII).

#include <atomic>

namespace srq::dds {

/// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>& installStopSignals();
/// The signal that set the flag (0 if none).
int stopSignal();

}  // namespace srq::dds

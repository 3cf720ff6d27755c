#pragma once
// The shared `main` of the DDS services: command line (--config, --domain-id, --partition,
// --log-level), log level, stop signals, service config with the overrides applied, and the one
// error boundary. Each service only says how to build and run its node.

#include <atomic>
#include <functional>
#include <string>

#include "srq/services/config_dds.hpp"

namespace srq::dds {

/// Builds the service's node from the loaded config and runs it until `stop` is set.
using ServiceRunner =
    std::function<void(const services::ServiceConfig& config, const std::atomic<bool>& stop)>;

/// Parses the command line, installs SIGINT/SIGTERM handlers, loads the service config and calls
/// `run`. Returns the process exit status: 0 on a clean stop, 2 on an srq::Error (printed as
/// "<name>: error: ..."), CLI11's status on a command-line error.
int runServiceMain(int argc, char** argv, const std::string& name, const std::string& description,
                   const ServiceRunner& run);

}  // namespace srq::dds

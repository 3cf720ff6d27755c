#pragma once
// The shared `main` of the DDS services: command line (--config, --domain-id, --partition,
// --log-level), log level, stop signals, service config with the overrides applied, and the one
// error boundary. Each service only says how to build and run its node. The DDS tools
// (srq-replay, srq-monitor) share the same main and their domain options.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "srq/services/config_dds.hpp"

namespace CLI {
class App;
}

namespace srq::dds {

/// The shared `main` of the DDS services and tools: keeps freed heap memory
/// (srq/base/heap.hpp), parses the command line `add_options` declares (help text
/// "<name>: <description>") and returns run()'s exit status; 2 after printing
/// "<name>: error: <what>" on stderr when run() throws an srq::Error, CLI11's status on a
/// command-line error.
int runToolMain(int argc, char** argv, const std::string& name, const std::string& description,
                const std::function<void(CLI::App& app)>& add_options,
                const std::function<int()>& run);

/// A --domain-id from the command line as a Participant's domain (nullopt: Cyclone's default).
/// @throws ConfigError "--domain-id: must be in 0..232" outside that range.
std::optional<std::uint32_t> domainOption(const std::optional<int>& domain_id);

/// A DDS tool's --domain-id and --partition (checked later by domainOption()).
void addDomainOptions(CLI::App& app, std::optional<int>& domain_id, std::string& partition);

/// Builds the service's node from the loaded config and runs it until `stop` is set.
using ServiceRunner =
    std::function<void(const services::ServiceConfig& config, const std::atomic<bool>& stop)>;

/// Parses the command line, installs SIGINT/SIGTERM handlers, loads the service config and calls
/// `run`. Returns the process exit status: 0 on a clean stop, 2 on an srq::Error (printed as
/// "<name>: error: ..."), CLI11's status on a command-line error.
int runServiceMain(int argc, char** argv, const std::string& name, const std::string& description,
                   const ServiceRunner& run);

}  // namespace srq::dds

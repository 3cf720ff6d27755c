#include "srq/services/dds/service_main.hpp"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "srq/base/errors.hpp"
#include "srq/base/heap.hpp"
#include "srq/services/dds/signals.hpp"

namespace srq::dds {

int runToolMain(int argc, char** argv, const std::string& name, const std::string& description,
                const std::function<void(CLI::App& app)>& add_options,
                const std::function<int()>& run) {
  keepFreedHeapMemory();  // frame buffers reuse their pages (srq/base/heap.hpp)
  CLI::App app{name + ": " + description};
  add_options(app);
  CLI11_PARSE(app, argc, argv);
  try {
    return run();
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return 2;
  }
}

std::optional<std::uint32_t> domainOption(const std::optional<int>& domain_id) {
  if (!domain_id) {
    return std::nullopt;
  }
  if (*domain_id < 0 || *domain_id > 232) {
    throw ConfigError("--domain-id: must be in 0..232");
  }
  return static_cast<std::uint32_t>(*domain_id);
}

void addDomainOptions(CLI::App& app, std::optional<int>& domain_id, std::string& partition) {
  app.add_option("--domain-id", domain_id, "DDS domain id (default: Cyclone's default)");
  app.add_option("--partition", partition, "DDS partition (default: none)");
}

int runServiceMain(int argc, char** argv, const std::string& name, const std::string& description,
                   const ServiceRunner& run) {
  std::string config;
  std::optional<int> domain_id;
  std::optional<std::string> partition;
  std::string log_level = "info";
  auto add_options = [&](CLI::App& app) {
    app.add_option("--config", config, "service config YAML (services/config/srq_service.yaml)")
        ->required();
    app.add_option("--domain-id", domain_id, "override dds.domain_id (0..232)");
    app.add_option("--partition", partition, "override dds.partition");
    app.add_option("--log-level", log_level, "spdlog level: debug, info, warn, error");
  };
  return runToolMain(argc, argv, name, description, add_options, [&] {
    spdlog::set_level(spdlog::level::from_str(log_level));
    const auto& stop = installStopSignals();
    services::ServiceConfig cfg = services::loadServiceConfig(config);
    if (domain_id) {
      cfg.dds.domain_id = domainOption(domain_id);
    }
    if (partition) {
      cfg.dds.partition = *partition;
    }
    run(cfg, stop);
    return 0;
  });
}

}  // namespace srq::dds

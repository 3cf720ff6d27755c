#include "srq/services/dds/service_main.hpp"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "srq/base/errors.hpp"
#include "srq/base/heap.hpp"
#include "srq/services/dds/signals.hpp"

namespace srq::dds {

int runServiceMain(int argc, char** argv, const std::string& name, const std::string& description,
                   const ServiceRunner& run) {
  keepFreedHeapMemory();  // frame buffers reuse their pages (srq/base/heap.hpp)
  CLI::App app{name + ": " + description};
  std::string config;
  std::optional<int> domain_id;
  std::optional<std::string> partition;
  std::string log_level = "info";
  app.add_option("--config", config, "service config YAML (services/config/srq_service.yaml)")
      ->required();
  app.add_option("--domain-id", domain_id, "override dds.domain_id (0..232)");
  app.add_option("--partition", partition, "override dds.partition");
  app.add_option("--log-level", log_level, "spdlog level: debug, info, warn, error");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  try {
    const auto& stop = installStopSignals();
    services::ServiceConfig cfg = services::loadServiceConfig(config);
    if (domain_id) {
      if (*domain_id < 0 || *domain_id > 232) {
        throw ConfigError("--domain-id: must be in 0..232");
      }
      cfg.dds.domain_id = static_cast<std::uint32_t>(*domain_id);
    }
    if (partition) {
      cfg.dds.partition = *partition;
    }
    run(cfg, stop);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return 2;
  }
}

}  // namespace srq::dds

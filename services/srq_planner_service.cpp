// srq-planner-service: speed limits and ego states in over DDS; a speed profile out for
// every new limit (srq/services/dds/planner_node.hpp).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "srq/risk/errors.hpp"
#include "srq/services/config_dds.hpp"
#include "srq/services/dds/planner_node.hpp"
#include "srq/services/dds/signals.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "srq-planner-service: subscribes rt/speed_limits and rt/ego_state; publishes "
      "rt/speed_profile (piecewise-jerk plan) and rt/srq/status. Ends cleanly on "
      "SIGINT/SIGTERM."};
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
    const auto& stop = srq::dds::installStopSignals();
    srq::services::ServiceConfig cfg = srq::services::loadServiceConfig(config);
    if (domain_id) {
      if (*domain_id < 0 || *domain_id > 232) {
        throw srq::ConfigError("--domain-id: must be in 0..232");
      }
      cfg.dds.domain_id = static_cast<std::uint32_t>(*domain_id);
    }
    if (partition) {
      cfg.dds.partition = *partition;
    }
    srq::dds::PlannerNode node(cfg);
    node.run(stop);
    return 0;
  } catch (const srq::Error& e) {
    std::fprintf(stderr, "srq-planner-service: error: %s\n", e.what());
    return 2;
  }
}

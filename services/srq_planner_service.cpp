// srq-planner-service: speed limits and ego states in over DDS; a speed profile out for
// every new limit (srq/services/dds/planner_node.hpp).
#include "srq/services/dds/planner_node.hpp"
#include "srq/services/dds/service_main.hpp"

int main(int argc, char** argv) {
  return srq::dds::runServiceMain(
      argc, argv, "srq-planner-service",
      "subscribes rt/speed_limits and rt/ego_state; publishes rt/speed_profile (piecewise-jerk "
      "plan) and rt/srq/status. Ends cleanly on SIGINT/SIGTERM.",
      [](const srq::services::ServiceConfig& cfg, const std::atomic<bool>& stop) {
        srq::dds::PlannerNode node(cfg);
        node.run(stop);
      });
}

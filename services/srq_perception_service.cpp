// srq-perception-service: point clouds and ego states in over DDS; risk image, heatmap,
// visibility grid and speed limits out for every frame (srq/services/dds/perception_node.hpp).
#include "srq/services/dds/perception_node.hpp"
#include "srq/services/dds/service_main.hpp"

int main(int argc, char** argv) {
  return srq::dds::runServiceMain(
      argc, argv, "srq-perception-service",
      "subscribes rt/points (PointCloud2) and rt/ego_state; publishes rt/occlusion_risk (32FC1), "
      "rt/occlusion_risk/heatmap (rgb8), rt/visibility (OccupancyGrid), rt/speed_limits and "
      "rt/srq/status. Ends cleanly on SIGINT/SIGTERM.",
      [](const srq::services::ServiceConfig& cfg, const std::atomic<bool>& stop) {
        srq::dds::PerceptionNode node(cfg);
        node.run(stop);
      });
}

#pragma once
// srq's DDS topics (ROS 2 naming: "rt/" + ROS topic) and the QoS each uses. Readers and writers
// of a topic take the same QoS from here, so they always match. Writers are RELIABLE, KEEP_LAST
// `depth`, XCDR1; TRANSIENT_LOCAL where a late joiner should get the last value (ego state, the
// visibility map, limits, profile, status, route). The services read sensor inputs (clouds, ego
// pose) with sensorInputQos(), which matches BEST_EFFORT and RELIABLE writers alike.

#include <string>

#include "srq/services/dds/qos.hpp"

namespace srq::dds::topics {

inline constexpr const char* kPoints = "rt/points";                   ///< PointCloud2 in
inline constexpr const char* kEgoState = "rt/ego_state";              ///< srq EgoState in
inline constexpr const char* kRisk = "rt/occlusion_risk";             ///< Image 32FC1 out
inline constexpr const char* kHeatmap = "rt/occlusion_risk/heatmap";  ///< Image rgb8 out
inline constexpr const char* kGridMap = "rt/occlusion_risk/grid";     ///< GridMap out
/// GridMap out: the class risk layers over the route corridor (the planner's input)
inline constexpr const char* kRouteGrid = "rt/occlusion_risk/route_grid";
inline constexpr const char* kRiskMapStop = "rt/occlusion_risk/stop";  ///< srq RiskMapStop
inline constexpr const char* kCostmap = "rt/occlusion_risk/costmap";   ///< OccupancyGrid out
inline constexpr const char* kVisibility = "rt/visibility";            ///< OccupancyGrid out
inline constexpr const char* kSpeedLimits = "rt/speed_limits";         ///< srq SpeedLimits
inline constexpr const char* kSpeedProfile = "rt/speed_profile";       ///< srq SpeedProfile out
inline constexpr const char* kStatus = "rt/srq/status";                ///< srq ServiceStatus out
inline constexpr const char* kRoute = "rt/srq/route";                  ///< srq Route in

/// The reader QoS of the sensor inputs (rt/points, the ego state or odometry): Qos::sensorData
/// (BEST_EFFORT, VOLATILE, KEEP_LAST `depth`), with `partition` when not empty. A lidar driver
/// publishes with ROS 2's sensor-data profile (BEST_EFFORT), which a RELIABLE reader never
/// matches; a lost cloud is better replaced by the next one than retransmitted late.
/// With `reliable` (config `sensor_reliability: reliable`): RELIABLE, VOLATILE instead, which
/// matches RELIABLE writers only but repairs lost fragments on a lossy network.
Qos sensorInputQos(int depth, const std::string& partition, bool reliable = false);

/// The QoS of `topic` (one of the above; others get the volatile standard QoS), with `depth`
/// and, when not empty, `partition`.
Qos qosFor(const std::string& topic, int depth, const std::string& partition);

}  // namespace srq::dds::topics

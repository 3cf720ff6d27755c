#pragma once
// The idlc-generated message structs (idl/*.idl), short C++ aliases for them, and the trait that
// maps each to its Cyclone type descriptor. Type names on the wire follow rmw_cyclonedds,
// e.g. "sensor_msgs::msg::dds_::Image_", so ROS 2 tools can subscribe without a bridge.

#include <dds/dds.h>

#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "grid_map_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"
#include "srq_msgs.h"
#include "std_msgs.h"

namespace srq::dds {

namespace msg {
using Time = builtin_interfaces_msg_dds__Time_;
using Header = std_msgs_msg_dds__Header_;
using Point = geometry_msgs_msg_dds__Point_;
using Quaternion = geometry_msgs_msg_dds__Quaternion_;
using Pose = geometry_msgs_msg_dds__Pose_;
using Vector3 = geometry_msgs_msg_dds__Vector3_;
using MultiArrayDimension = std_msgs_msg_dds__MultiArrayDimension_;
using Float32MultiArray = std_msgs_msg_dds__Float32MultiArray_;
using Odometry = nav_msgs_msg_dds__Odometry_;
using GridMap = grid_map_msgs_msg_dds__GridMap_;
using Route = srq_msgs_msg_dds__Route_;
using RiskMapStop = srq_msgs_msg_dds__RiskMapStop_;
using Image = sensor_msgs_msg_dds__Image_;
using PointField = sensor_msgs_msg_dds__PointField_;
using PointCloud2 = sensor_msgs_msg_dds__PointCloud2_;
using MapMetaData = nav_msgs_msg_dds__MapMetaData_;
using OccupancyGrid = nav_msgs_msg_dds__OccupancyGrid_;
using EgoState = srq_msgs_msg_dds__EgoState_;
using SpeedLimit = srq_msgs_msg_dds__SpeedLimit_;
using SpeedLimits = srq_msgs_msg_dds__SpeedLimits_;
using SpeedProfile = srq_msgs_msg_dds__SpeedProfile_;
using ServiceStatus = srq_msgs_msg_dds__ServiceStatus_;
}  // namespace msg

/// Maps a generated message struct to its type descriptor; specialised for every topic type.
template <typename T>
struct TopicTraits;

// A macro because it pastes the idlc descriptor name (CType##_desc); no template can.
// NOLINTNEXTLINE(cppcoreguidelines-macro-usage)
#define SRQ_DDS_TOPIC_TYPE(CType)                                              \
  template <>                                                                  \
  struct TopicTraits<CType> {                                                  \
    static const dds_topic_descriptor_t& descriptor() { return CType##_desc; } \
    static const char* typeName() { return CType##_desc.m_typename; }          \
  };

SRQ_DDS_TOPIC_TYPE(sensor_msgs_msg_dds__Image_)
SRQ_DDS_TOPIC_TYPE(sensor_msgs_msg_dds__PointCloud2_)
SRQ_DDS_TOPIC_TYPE(nav_msgs_msg_dds__OccupancyGrid_)
SRQ_DDS_TOPIC_TYPE(nav_msgs_msg_dds__Odometry_)
SRQ_DDS_TOPIC_TYPE(grid_map_msgs_msg_dds__GridMap_)
SRQ_DDS_TOPIC_TYPE(srq_msgs_msg_dds__EgoState_)
SRQ_DDS_TOPIC_TYPE(srq_msgs_msg_dds__Route_)
SRQ_DDS_TOPIC_TYPE(srq_msgs_msg_dds__RiskMapStop_)
SRQ_DDS_TOPIC_TYPE(srq_msgs_msg_dds__SpeedLimits_)
SRQ_DDS_TOPIC_TYPE(srq_msgs_msg_dds__SpeedProfile_)
SRQ_DDS_TOPIC_TYPE(srq_msgs_msg_dds__ServiceStatus_)

#undef SRQ_DDS_TOPIC_TYPE

}  // namespace srq::dds

#pragma once
// ros2msg definitions of the types srq writes to bags: MCAP stores them as schemas (the
// concatenated form rosbag2_storage_mcap writes: the type, then every nested type after a line of
// 80 '=' and "MSG: pkg/Name"), so Foxglove decodes the messages without a ROS installation.

#include <string>

namespace srq::bag {

/// The definition of `type` ("sensor_msgs/msg/Image", ...), or "" for a type srq does not know.
std::string messageDefinition(const std::string& type);

}  // namespace srq::bag

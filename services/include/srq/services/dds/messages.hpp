#pragma once
// Owning holders for outgoing messages. The generated C structs hold raw char* and sequence
// pointers; a holder keeps the strings and arrays in C++ containers and view() returns the C
// struct pointing into them (valid until the holder is modified, moved or destroyed). Writer<T>
// serialises during write(), so `writer.write(holder.view())` needs no other copy.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "srq/services/dds/types.hpp"

namespace srq::dds {

/// Header fields in C++ form.
struct HeaderValue {
  double stamp_s = 0.0;  ///< [s] since the epoch (or the recording's clock), >= 0
  std::string frame_id;
};

class ImageMessage {
 public:
  HeaderValue header;
  std::uint32_t height = 0;  ///< [rows]
  std::uint32_t width = 0;   ///< [columns]
  std::string encoding;      ///< "32FC1", "rgb8"
  bool is_bigendian = false;
  std::uint32_t step = 0;  ///< [bytes] per row
  std::vector<std::uint8_t> data;

  const msg::Image& view();

 private:
  msg::Image msg_{};
};

class OccupancyGridMessage {
 public:
  HeaderValue header;
  float resolution_m = 0.0F;  ///< [m/cell]
  std::uint32_t width = 0;    ///< [cells]
  std::uint32_t height = 0;   ///< [cells]
  double origin_x_m = 0.0;    ///< [m] map-frame x of cell (0,0)'s lower-left corner
  double origin_y_m = 0.0;    ///< [m]
  std::vector<std::int8_t> data;

  const msg::OccupancyGrid& view();

 private:
  msg::OccupancyGrid msg_{};
};

/// grid_map_msgs/GridMap: layers of one size_x x size_y matrix each, stored column-major as
/// grid_map does (docs/grid_map.md). data[l][c * size_x + r] is layer l at row r, column c.
class GridMapMessage {
 public:
  HeaderValue header;
  double resolution_m = 0.0;  ///< [m/cell]
  double length_x_m = 0.0;    ///< [m] size_x x resolution
  double length_y_m = 0.0;    ///< [m] size_y x resolution
  double center_x_m = 0.0;    ///< [m] the map's centre (info.pose.position), identity orientation
  double center_y_m = 0.0;    ///< [m]
  std::uint32_t size_x = 0;   ///< [cells] matrix rows (along x)
  std::uint32_t size_y = 0;   ///< [cells] matrix columns (along y)
  std::vector<std::string> layers;
  std::vector<std::string> basic_layers;
  std::vector<std::vector<float>> data;  ///< one per layer, size_x x size_y, column-major

  /// @throws InvalidArgument if a layer's size is not size_x x size_y or layers and data differ
  /// in number.
  const msg::GridMap& view();

 private:
  std::vector<char*> c_layers_, c_basic_;
  std::vector<msg::Float32MultiArray> c_data_;
  std::vector<std::array<msg::MultiArrayDimension, 2>> c_dims_;
  std::string column_label_ = "column_index";
  std::string row_label_ = "row_index";
  msg::GridMap msg_{};
};

/// One PointCloud2 field description.
struct PointFieldValue {
  std::string name;
  std::uint32_t offset = 0;   ///< [bytes]
  std::uint8_t datatype = 7;  ///< ROS PointField constant (7 = FLOAT32)
  std::uint32_t count = 1;
};

class PointCloud2Message {
 public:
  HeaderValue header;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<PointFieldValue> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;  ///< [bytes]
  std::uint32_t row_step = 0;    ///< [bytes]
  std::vector<std::uint8_t> data;
  bool is_dense = true;

  const msg::PointCloud2& view();

 private:
  std::vector<msg::PointField> c_fields_;
  msg::PointCloud2 msg_{};
};

class EgoStateMessage {
 public:
  HeaderValue header;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;         ///< [m] position, map frame
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;  ///< orientation
  double speed_mps = 0.0;                         ///< [m/s]
  double acceleration_mps2 = 0.0;                 ///< [m/s^2]

  const msg::EgoState& view();

 private:
  msg::EgoState msg_{};
};

/// nav_msgs/Odometry (covariances 0): the pose of child_frame_id in header.frame_id, the twist
/// in child_frame_id.
class OdometryMessage {
 public:
  HeaderValue header;  ///< frame_id: the pose's frame ("map")
  std::string child_frame_id = "base_link";
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;           ///< [m] position
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;    ///< orientation
  double vx_mps = 0.0, vy_mps = 0.0, vz_mps = 0.0;  ///< [m/s] twist.linear
  double wz_radps = 0.0;                            ///< [rad/s] twist.angular.z

  const msg::Odometry& view();

 private:
  msg::Odometry msg_{};
};

/// srq_msgs/Route: lane ids of the loaded lane map, each a successor of the one before.
class RouteMessage {
 public:
  HeaderValue header;
  std::vector<std::int64_t> lane_ids;

  const msg::Route& view();

 private:
  msg::Route msg_{};
};

/// The srq RiskMapStop of a risk map (srq_msgs.idl).
class RiskMapStopMessage {
 public:
  HeaderValue header;
  bool assessed = true;
  bool has_stop = false;
  double x_m = 0.0;  ///< [m] stop point in header.frame_id
  double y_m = 0.0;  ///< [m]

  const msg::RiskMapStop& view();

 private:
  msg::RiskMapStop msg_{};
};

/// One speed limit interval (srq_msgs SpeedLimit).
struct SpeedLimitValue {
  double s_start_m = 0.0;
  double s_end_m = 0.0;
  double v_max_mps = 0.0;
  std::string reason;  ///< "road", "occlusion", "stop"
  double risk = 0.0;   ///< [risk] cluster risk r_c of an "occlusion" entry
};

class SpeedLimitsMessage {
 public:
  HeaderValue header;
  double ego_s_m = 0.0;          ///< [m]
  double stop_decel_mps2 = 2.0;  ///< [m/s^2]
  double stop_margin_m = 2.0;    ///< [m]
  std::vector<SpeedLimitValue> limits;

  const msg::SpeedLimits& view();

 private:
  std::vector<msg::SpeedLimit> c_limits_;
  msg::SpeedLimits msg_{};
};

class SpeedProfileMessage {
 public:
  HeaderValue header;
  std::vector<double> t_s, s_m, v_mps, a_mps2, j_mps3;
  std::string termination;
  std::int32_t iterations = 0;
  double final_cost = 0.0;
  double max_violation_mps = 0.0;
  bool usable = false;
  std::string status;

  const msg::SpeedProfile& view();

 private:
  msg::SpeedProfile msg_{};
};

class ServiceStatusMessage {
 public:
  HeaderValue header;
  std::string node;
  std::uint64_t received = 0;
  std::uint64_t rejected = 0;
  std::uint64_t published = 0;
  std::uint64_t failed = 0;
  std::string last_rejection;
  std::uint64_t misregistered = 0;  ///< frames not assessed (stop limit published)
  std::string last_misregistration;
  std::uint64_t degenerate = 0;  ///< frames with a degenerate scan (assessed all OCCLUDED)
  std::uint64_t input_gaps = 0;  ///< InputMonitor::gaps()
  std::uint64_t stalls = 0;      ///< InputMonitor::stalls()
  bool stale = false;            ///< InputMonitor::stale()
  double input_age_s = -1.0;     ///< [s] InputMonitor::ageS()
  std::string last_fault;        ///< InputMonitor::lastFault()

  const msg::ServiceStatus& view();

 private:
  msg::ServiceStatus msg_{};
};

/// [s] -> builtin_interfaces Time. @throws InvalidArgument if not finite, negative or past 2038.
msg::Time toTime(double stamp_s);
/// builtin_interfaces Time -> [s] (no validation; see validateStamp()).
double toSeconds(const msg::Time& t);

}  // namespace srq::dds

#include "srq/services/dds/messages.hpp"

#include <cmath>
#include <limits>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

// Sequences and strings that point into C++ storage. _release = false: Cyclone never frees them
// (write() only reads).
template <typename Seq, typename V>
void pointSeq(Seq& seq, V& vec) {
  seq._maximum = static_cast<std::uint32_t>(vec.size());
  seq._length = static_cast<std::uint32_t>(vec.size());
  seq._buffer = vec.empty() ? nullptr : vec.data();
  seq._release = false;
}

char* cstr(std::string& s) { return s.data(); }

void fillHeader(msg::Header& h, HeaderValue& v) {
  h.stamp = toTime(v.stamp_s);
  h.frame_id = cstr(v.frame_id);
}

// The pose of a grid's corner or centre: grids lie axis-aligned in the map plane (z = 0).
msg::Pose planarPose(double x_m, double y_m) {
  return {msg::Point{x_m, y_m, 0.0}, msg::Quaternion{0.0, 0.0, 0.0, 1.0}};
}

// A sequence<string> over `strings`; `ptrs` holds the char* the sequence points to.
template <typename Seq>
void pointStrings(Seq& seq, std::vector<char*>& ptrs, std::vector<std::string>& strings) {
  ptrs.clear();
  for (std::string& s : strings) {
    ptrs.push_back(cstr(s));
  }
  pointSeq(seq, ptrs);
}

}  // namespace

msg::Time toTime(double stamp_s) {
  if (!std::isfinite(stamp_s) || stamp_s < 0.0 ||
      stamp_s >= static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throw InvalidArgument("toTime: stamp " + std::to_string(stamp_s) +
                          " s is not a finite time in [0, 2^31) s");
  }
  msg::Time t{};
  auto sec = static_cast<std::int64_t>(std::floor(stamp_s));
  auto nsec = static_cast<std::int64_t>(std::llround((stamp_s - static_cast<double>(sec)) * 1e9));
  if (nsec >= 1000000000) {
    ++sec;
    nsec -= 1000000000;
  }
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(nsec);
  return t;
}

double toSeconds(const msg::Time& t) {
  return static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec);
}

const msg::Image& ImageMessage::view() {
  fillHeader(msg_.header, header);
  msg_.height = height;
  msg_.width = width;
  msg_.encoding = cstr(encoding);
  msg_.is_bigendian = is_bigendian ? 1 : 0;
  msg_.step = step;
  pointSeq(msg_.data, data);
  return msg_;
}

const msg::OccupancyGrid& OccupancyGridMessage::view() {
  fillHeader(msg_.header, header);
  msg_.info.map_load_time = msg_.header.stamp;
  msg_.info.resolution = resolution_m;
  msg_.info.width = width;
  msg_.info.height = height;
  msg_.info.origin = planarPose(origin_x_m, origin_y_m);
  pointSeq(msg_.data, data);
  return msg_;
}

const msg::PointCloud2& PointCloud2Message::view() {
  fillHeader(msg_.header, header);
  msg_.height = height;
  msg_.width = width;
  c_fields_.resize(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    c_fields_[i].name = cstr(fields[i].name);
    c_fields_[i].offset = fields[i].offset;
    c_fields_[i].datatype = fields[i].datatype;
    c_fields_[i].count = fields[i].count;
  }
  pointSeq(msg_.fields, c_fields_);
  msg_.is_bigendian = is_bigendian;
  msg_.point_step = point_step;
  msg_.row_step = row_step;
  pointSeq(msg_.data, data);
  msg_.is_dense = is_dense;
  return msg_;
}

const msg::EgoState& EgoStateMessage::view() {
  fillHeader(msg_.header, header);
  msg_.pose.position = msg::Point{x_m, y_m, z_m};
  msg_.pose.orientation = msg::Quaternion{qx, qy, qz, qw};
  msg_.speed_mps = speed_mps;
  msg_.acceleration_mps2 = acceleration_mps2;
  return msg_;
}

const msg::GridMap& GridMapMessage::view() {
  const std::size_t cells = static_cast<std::size_t>(size_x) * size_y;
  if (data.size() != layers.size()) {
    throw InvalidArgument("GridMapMessage: " + std::to_string(layers.size()) + " layers but " +
                          std::to_string(data.size()) + " data arrays");
  }
  for (std::size_t l = 0; l < data.size(); ++l) {
    if (data[l].size() != cells) {
      throw InvalidArgument("GridMapMessage: layer '" + layers[l] + "' has " +
                            std::to_string(data[l].size()) + " values, expected " +
                            std::to_string(size_x) + " x " + std::to_string(size_y));
    }
  }
  fillHeader(msg_.header, header);
  msg_.info.resolution = resolution_m;
  msg_.info.length_x = length_x_m;
  msg_.info.length_y = length_y_m;
  msg_.info.pose = planarPose(center_x_m, center_y_m);
  pointStrings(msg_.layers, c_layers_, layers);
  pointStrings(msg_.basic_layers, c_basic_, basic_layers);
  c_dims_.resize(data.size());
  c_data_.resize(data.size());
  for (std::size_t l = 0; l < data.size(); ++l) {
    // grid_map's column-major layout: outer dimension the columns, inner the rows.
    c_dims_[l][0] = {cstr(column_label_), size_y, static_cast<std::uint32_t>(cells)};
    c_dims_[l][1] = {cstr(row_label_), size_x, size_x};
    msg::Float32MultiArray& a = c_data_[l];
    a.layout.dim._maximum = 2;
    a.layout.dim._length = 2;
    a.layout.dim._buffer = c_dims_[l].data();
    a.layout.dim._release = false;
    a.layout.data_offset = 0;
    pointSeq(a.data, data[l]);
  }
  pointSeq(msg_.data, c_data_);
  msg_.outer_start_index = 0;
  msg_.inner_start_index = 0;
  return msg_;
}

const msg::Odometry& OdometryMessage::view() {
  fillHeader(msg_.header, header);
  msg_.child_frame_id = cstr(child_frame_id);
  msg_.pose.pose.position = msg::Point{x_m, y_m, z_m};
  msg_.pose.pose.orientation = msg::Quaternion{qx, qy, qz, qw};
  msg_.twist.twist.linear = msg::Vector3{vx_mps, vy_mps, vz_mps};
  msg_.twist.twist.angular = msg::Vector3{0.0, 0.0, wz_radps};
  return msg_;
}

const msg::Route& RouteMessage::view() {
  fillHeader(msg_.header, header);
  pointSeq(msg_.lane_ids, lane_ids);
  return msg_;
}

const msg::RiskMapStop& RiskMapStopMessage::view() {
  fillHeader(msg_.header, header);
  msg_.assessed = assessed;
  msg_.has_stop = has_stop;
  msg_.x_m = x_m;
  msg_.y_m = y_m;
  return msg_;
}

const msg::SpeedLimits& SpeedLimitsMessage::view() {
  fillHeader(msg_.header, header);
  msg_.ego_s_m = ego_s_m;
  msg_.stop_decel_mps2 = stop_decel_mps2;
  msg_.stop_margin_m = stop_margin_m;
  c_limits_.resize(limits.size());
  for (std::size_t i = 0; i < limits.size(); ++i) {
    c_limits_[i].s_start_m = limits[i].s_start_m;
    c_limits_[i].s_end_m = limits[i].s_end_m;
    c_limits_[i].v_max_mps = limits[i].v_max_mps;
    c_limits_[i].reason = cstr(limits[i].reason);
    c_limits_[i].risk = limits[i].risk;
  }
  pointSeq(msg_.limits, c_limits_);
  return msg_;
}

const msg::SpeedProfile& SpeedProfileMessage::view() {
  fillHeader(msg_.header, header);
  pointSeq(msg_.t_s, t_s);
  pointSeq(msg_.s_m, s_m);
  pointSeq(msg_.v_mps, v_mps);
  pointSeq(msg_.a_mps2, a_mps2);
  pointSeq(msg_.j_mps3, j_mps3);
  msg_.termination = cstr(termination);
  msg_.iterations = iterations;
  msg_.final_cost = final_cost;
  msg_.max_violation_mps = max_violation_mps;
  msg_.usable = usable;
  msg_.status = cstr(status);
  return msg_;
}

const msg::ServiceStatus& ServiceStatusMessage::view() {
  fillHeader(msg_.header, header);
  msg_.node = cstr(node);
  msg_.received = received;
  msg_.rejected = rejected;
  msg_.published = published;
  msg_.failed = failed;
  msg_.last_rejection = cstr(last_rejection);
  msg_.misregistered = misregistered;
  msg_.last_misregistration = cstr(last_misregistration);
  msg_.degenerate = degenerate;
  msg_.input_gaps = input_gaps;
  msg_.stalls = stalls;
  msg_.stale = stale;
  msg_.input_age_s = input_age_s;
  msg_.last_fault = cstr(last_fault);
  return msg_;
}

}  // namespace srq::dds

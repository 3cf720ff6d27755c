#include "srq/services/dds/convert.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

constexpr bool kHostBigEndian = std::endian::native == std::endian::big;

[[noreturn]] void invalid(const std::string& field, const std::string& what) {
  throw ValidationError(field + ": " + what);
}

/// The size check of a message's data that is an a x b block (rows x row bytes, width x
/// height): one wording for every such message, "has <n> <unit>, expected <a_name> <a> x
/// <b_name> <b> = <a b>".
void requireBlockLength(const std::string& field, std::uint64_t length, const char* unit,
                        const char* a_name, std::uint64_t a, const char* b_name, std::uint64_t b) {
  const std::uint64_t expected = a * b;
  if (length != expected) {
    invalid(field, "has " + std::to_string(length) + " " + unit + ", expected " + a_name + " " +
                       std::to_string(a) + " x " + b_name + " " + std::to_string(b) + " = " +
                       std::to_string(expected));
  }
}

std::string str(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

bool finite3(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

struct FieldSlot {
  std::uint32_t offset = 0;
};

/// The byte offset of a named FLOAT32 field, validated against point_step.
std::optional<FieldSlot> findFloatField(const msg::PointCloud2& m, const char* name,
                                        bool required) {
  for (std::uint32_t i = 0; i < m.fields._length; ++i) {
    const msg::PointField& f = m.fields._buffer[i];
    if (str(f.name) != name) {
      continue;
    }
    const std::string where = "PointCloud2.fields[" + std::to_string(i) + "] (" + name + ")";
    if (f.datatype != point_field::kFloat32) {
      if (!required) {
        return std::nullopt;  // e.g. uint16 intensity: not read, not an error
      }
      invalid(where + ".datatype", "is " + std::to_string(f.datatype) + ", expected 7 (FLOAT32)");
    }
    if (f.count < 1) {
      invalid(where + ".count", "is 0, expected >= 1");
    }
    if (static_cast<std::uint64_t>(f.offset) + 4 > m.point_step) {
      invalid(where + ".offset", std::to_string(f.offset) + " + 4 bytes exceeds point_step " +
                                     std::to_string(m.point_step));
    }
    return FieldSlot{f.offset};
  }
  if (required) {
    invalid("PointCloud2.fields", std::string("no field named '") + name + "'");
  }
  return std::nullopt;
}

float readFloat(const std::uint8_t* p) {
  float v = 0.0F;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

risk::EgoState StampedEgoState::toRiskEgo() const {
  risk::EgoState e;
  e.position_m = pose_map.translation().head<2>();
  const Eigen::Vector3d x_axis = pose_map.linear().col(0);
  e.yaw_rad = std::atan2(x_axis.y(), x_axis.x());
  e.speed_mps = speed_mps;
  e.accel_mps2 = accel_mps2;
  return e;
}

double validateStamp(const msg::Time& stamp, const std::string& what) {
  if (stamp.nanosec >= 1000000000U) {
    invalid(what + ".stamp.nanosec", std::to_string(stamp.nanosec) + " is not below 1e9");
  }
  if (stamp.sec < 0) {
    invalid(what + ".stamp.sec", std::to_string(stamp.sec) + " is negative");
  }
  return toSeconds(stamp);
}

// ---- outgoing ----------------------------------------------------------------------------------

ImageMessage toRiskImage(const FloatGrid& risk, const HeaderValue& header) {
  const GridGeometry& g = risk.geometry;
  if (risk.values.size() != g.cellCount()) {
    throw InvalidArgument("toRiskImage: " + std::to_string(risk.values.size()) + " values for a " +
                          std::to_string(g.width) + " x " + std::to_string(g.height) + " grid");
  }
  ImageMessage img;
  img.header = header;
  img.width = static_cast<std::uint32_t>(g.width);
  img.height = static_cast<std::uint32_t>(g.height);
  img.encoding = "32FC1";
  img.is_bigendian = kHostBigEndian;
  img.step = img.width * static_cast<std::uint32_t>(sizeof(float));
  img.data.resize(static_cast<std::size_t>(img.step) * img.height);
  // Flip: image row r shows raster row (height - 1 - r), so +y is up.
  for (int r = 0; r < g.height; ++r) {
    const float* src = risk.values.data() + static_cast<std::size_t>(g.height - 1 - r) *
                                                static_cast<std::size_t>(g.width);
    std::memcpy(img.data.data() + static_cast<std::size_t>(r) * img.step, src, img.step);
  }
  return img;
}

ImageMessage toRgbImage(std::uint32_t width, std::uint32_t height,
                        std::span<const std::uint8_t> rgb, const HeaderValue& header) {
  const std::size_t expected = static_cast<std::size_t>(width) * height * 3;
  if (rgb.size() != expected) {
    throw InvalidArgument("toRgbImage: " + std::to_string(rgb.size()) + " bytes for " +
                          std::to_string(width) + " x " + std::to_string(height) + " x 3");
  }
  ImageMessage img;
  img.header = header;
  img.width = width;
  img.height = height;
  img.encoding = "rgb8";
  img.is_bigendian = false;
  img.step = width * 3;
  img.data.assign(rgb.begin(), rgb.end());
  return img;
}

OccupancyGridMessage toOccupancyGrid(const VisibilityGrid& grid, const HeaderValue& header) {
  const GridGeometry& g = grid.geometry;
  if (grid.cells.size() != g.cellCount()) {
    throw InvalidArgument("toOccupancyGrid: " + std::to_string(grid.cells.size()) +
                          " cells for a " + std::to_string(g.width) + " x " +
                          std::to_string(g.height) + " grid");
  }
  OccupancyGridMessage m;
  m.header = header;
  m.resolution_m = static_cast<float>(g.resolution_m);
  m.width = static_cast<std::uint32_t>(g.width);
  m.height = static_cast<std::uint32_t>(g.height);
  m.origin_x_m = g.origin_m.x();
  m.origin_y_m = g.origin_m.y();
  m.data.resize(grid.cells.size());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    switch (grid.cells[i]) {
      case CellState::kOccupied:
        m.data[i] = kGridOccupied;
        break;
      case CellState::kVisible:
        m.data[i] = kGridVisible;
        break;
      case CellState::kOccluded:
        m.data[i] = kGridOccluded;
        break;
    }
  }
  return m;
}

namespace {

/// Throws InvalidArgument unless raster b (`b_name`) has a's geometry and both hold one value per
/// cell.
void requireSameGeometry(const GridGeometry& g, std::size_t a_values, const GridGeometry& r,
                         std::size_t b_values, const char* b_name, const char* what) {
  if (g.width != r.width || g.height != r.height || g.resolution_m != r.resolution_m ||
      g.origin_m != r.origin_m) {
    throw InvalidArgument(std::string(what) + ": the " + b_name +
                          " and visibility rasters differ in geometry");
  }
  if (a_values != g.cellCount() || b_values != g.cellCount()) {
    throw InvalidArgument(std::string(what) + ": raster sizes differ from the geometry");
  }
}

void requireSameRaster(const VisibilityGrid& visibility, const FloatGrid& risk, const char* what) {
  requireSameGeometry(visibility.geometry, visibility.cells.size(), risk.geometry,
                      risk.values.size(), "risk", what);
}

void requireSameRaster(const VisibilityGrid& visibility, const VisibilityGrid& tracked,
                       const char* what) {
  requireSameGeometry(visibility.geometry, visibility.cells.size(), tracked.geometry,
                      tracked.cells.size(), "tracked", what);
}

// A GridMap's header and geometry for raster `g` (no layers yet).
GridMapMessage gridMapOn(const GridGeometry& g, const HeaderValue& header) {
  GridMapMessage m;
  m.header = header;
  m.resolution_m = g.resolution_m;
  m.size_x = static_cast<std::uint32_t>(g.width);
  m.size_y = static_cast<std::uint32_t>(g.height);
  m.length_x_m = g.resolution_m * g.width;
  m.length_y_m = g.resolution_m * g.height;
  m.center_x_m = g.origin_m.x() + 0.5 * m.length_x_m;
  m.center_y_m = g.origin_m.y() + 0.5 * m.length_y_m;
  return m;
}

}  // namespace

GridMapMessage toRouteGridMap(const FloatGrid& vehicle_risk, const FloatGrid& pedestrian_risk,
                              const CellWindow& window, const HeaderValue& header) {
  requireSameGeometry(vehicle_risk.geometry, vehicle_risk.values.size(), pedestrian_risk.geometry,
                      pedestrian_risk.values.size(), "pedestrian_risk", "toRouteGridMap");
  if (window.empty()) {
    throw InvalidArgument("toRouteGridMap: empty window (the route misses the raster)");
  }
  const FloatGrid v = cropGrid(vehicle_risk, window);
  const FloatGrid p = cropGrid(pedestrian_risk, window);
  GridMapMessage m = gridMapOn(v.geometry, header);
  m.layers = {grid_layers::kVehicleRisk, grid_layers::kPedestrianRisk};
  // The layout of toGridMap(): column-major data[k] is cell N - 1 - k.
  m.data = {std::vector<float>(v.values.rbegin(), v.values.rend()),
            std::vector<float>(p.values.rbegin(), p.values.rend())};
  return m;
}

GridMapMessage toGridMap(const VisibilityGrid& visibility, const FloatGrid& risk,
                         const HeaderValue& header, const FloatGrid* vehicle_risk,
                         const FloatGrid* pedestrian_risk, const TrackedRasters& tracked) {
  requireSameRaster(visibility, risk, "toGridMap");
  if ((tracked.vehicle == nullptr) != (tracked.pedestrian == nullptr)) {
    throw InvalidArgument("toGridMap: the tracked vehicle and pedestrian rasters go together");
  }
  const bool memory = tracked.vehicle != nullptr;
  if (memory) {
    requireSameRaster(visibility, *tracked.vehicle, "toGridMap");
    requireSameRaster(visibility, *tracked.pedestrian, "toGridMap");
  }
  if ((vehicle_risk == nullptr) != (pedestrian_risk == nullptr)) {
    throw InvalidArgument("toGridMap: vehicle_risk and pedestrian_risk go together");
  }
  const bool classes = vehicle_risk != nullptr;
  if (classes) {
    requireSameRaster(visibility, *vehicle_risk, "toGridMap");
    requireSameRaster(visibility, *pedestrian_risk, "toGridMap");
  }
  const GridGeometry& g = visibility.geometry;
  GridMapMessage m = gridMapOn(g, header);
  m.layers = {grid_layers::kVisibility, grid_layers::kOccupied, grid_layers::kRisk};
  if (classes) {
    m.layers.emplace_back(grid_layers::kVehicleRisk);
    m.layers.emplace_back(grid_layers::kPedestrianRisk);
  }
  const std::size_t l_memory = m.layers.size();
  if (memory) {
    m.layers.emplace_back(grid_layers::kPhantomVehicleSpace);
    m.layers.emplace_back(grid_layers::kPhantomPedestrianSpace);
  }
  const std::size_t n = g.cellCount();
  m.data.assign(m.layers.size(), std::vector<float>(n, 0.0F));
  for (std::size_t k = 0; k < n; ++k) {
    // grid_map index (r, c) = raster cell (width - 1 - r, height - 1 - c), stored at c * width +
    // r: the raster's linear index reversed.
    const std::size_t cell = n - 1 - k;
    m.data[0][k] = visibility.cells[cell] == CellState::kVisible ? 1.0F : 0.0F;
    m.data[1][k] = visibility.cells[cell] == CellState::kOccupied ? 1.0F : 0.0F;
    m.data[2][k] = risk.values[cell];
    if (classes) {
      m.data[3][k] = vehicle_risk->values[cell];
      m.data[4][k] = pedestrian_risk->values[cell];
    }
    if (memory) {
      m.data[l_memory][k] = tracked.vehicle->cells[cell] == CellState::kOccluded ? 1.0F : 0.0F;
      m.data[l_memory + 1][k] =
          tracked.pedestrian->cells[cell] == CellState::kOccluded ? 1.0F : 0.0F;
    }
  }
  return m;
}

OccupancyGridMessage toRiskCostmap(const FloatGrid& risk, const VisibilityGrid& visibility,
                                   double full_scale_risk, const HeaderValue& header) {
  requireSameRaster(visibility, risk, "toRiskCostmap");
  if (!(std::isfinite(full_scale_risk) && full_scale_risk > 0.0)) {
    throw InvalidArgument("toRiskCostmap: full_scale_risk must be a finite value > 0");
  }
  OccupancyGridMessage m = toOccupancyGrid(visibility, header);
  for (std::size_t i = 0; i < m.data.size(); ++i) {
    const double r = risk.values[i];
    if (!std::isfinite(r)) {
      m.data[i] = 100;  // never less than the worst cost
    } else if (r > 0.0) {
      m.data[i] =
          static_cast<std::int8_t>(std::clamp(std::ceil(100.0 * r / full_scale_risk), 1.0, 100.0));
    } else {
      // No risk: unknown where nothing was seen (absence of evidence is not free space).
      m.data[i] = visibility.cells[i] == CellState::kOccluded ? kGridOccluded : kGridVisible;
    }
  }
  return m;
}

PointCloud2Message toPointCloud2(const srq::PointCloud& cloud, const HeaderValue& header) {
  return point_field::xyziMessage<PointCloud2Message>(cloud, header);
}

EgoStateMessage toEgoStateMessage(const StampedEgoState& ego, const std::string& frame_id) {
  EgoStateMessage m;
  m.header = {ego.stamp_s, frame_id};
  const Eigen::Vector3d t = ego.pose_map.translation();
  m.x_m = t.x();
  m.y_m = t.y();
  m.z_m = t.z();
  const Eigen::Quaterniond q(ego.pose_map.linear());
  m.qx = q.x();
  m.qy = q.y();
  m.qz = q.z();
  m.qw = q.w();
  m.speed_mps = ego.speed_mps;
  m.acceleration_mps2 = ego.accel_mps2;
  return m;
}

// ---- incoming ----------------------------------------------------------------------------------

StampedCloud fromPointCloud2(const msg::PointCloud2& m) {
  StampedCloud out;
  out.header.stamp_s = validateStamp(m.header.stamp, "PointCloud2.header");
  out.header.frame_id = str(m.header.frame_id);
  if (m.is_bigendian != kHostBigEndian) {
    invalid("PointCloud2.is_bigendian", "byte order differs from this host (not supported)");
  }
  if (m.point_step == 0) {
    invalid("PointCloud2.point_step", "is 0");
  }
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(m.width) * m.point_step;
  if (m.row_step < row_bytes) {
    invalid("PointCloud2.row_step", std::to_string(m.row_step) + " is less than width " +
                                        std::to_string(m.width) + " x point_step " +
                                        std::to_string(m.point_step));
  }
  requireBlockLength("PointCloud2.data", m.data._length, "bytes", "height", m.height, "row_step",
                     m.row_step);
  const FieldSlot fx = *findFloatField(m, "x", true);
  const FieldSlot fy = *findFloatField(m, "y", true);
  const FieldSlot fz = *findFloatField(m, "z", true);
  const std::optional<FieldSlot> fi = findFloatField(m, "intensity", false);

  const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
  if (n == 0) {
    return out;  // no points (a 0-wide cloud may still claim 4e9 empty rows: do not walk them)
  }
  out.cloud.xyz.reserve(n);
  if (fi) {
    out.cloud.intensity.reserve(n);
  }
  for (std::uint32_t r = 0; r < m.height; ++r) {
    const std::uint8_t* row = m.data._buffer + static_cast<std::size_t>(r) * m.row_step;
    for (std::uint32_t c = 0; c < m.width; ++c) {
      const std::uint8_t* p = row + static_cast<std::size_t>(c) * m.point_step;
      const srq::Point3f xyz(readFloat(p + fx.offset), readFloat(p + fy.offset),
                             readFloat(p + fz.offset));
      if (!xyz.allFinite()) {
        ++out.dropped_non_finite;  // NaN padding of organised clouds is normal, not an error
        continue;
      }
      out.cloud.xyz.push_back(xyz);
      if (fi) {
        out.cloud.intensity.push_back(readFloat(p + fi->offset));
      }
    }
  }
  return out;
}

namespace {

/// T_map_body of a pose message, validated; `what` prefixes the field names ("EgoState.pose").
Eigen::Isometry3d poseFrom(const msg::Pose& pose, const std::string& what) {
  const msg::Point& p = pose.position;
  if (!finite3(p.x, p.y, p.z)) {
    std::string axis = "z";
    if (!std::isfinite(p.x)) {
      axis = "x";
    } else if (!std::isfinite(p.y)) {
      axis = "y";
    }
    invalid(what + ".position." + axis, "is not finite");
  }
  const msg::Quaternion& q = pose.orientation;
  if (!finite3(q.x, q.y, q.z) || !std::isfinite(q.w)) {
    invalid(what + ".orientation", "is not finite");
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (norm < 0.5 || norm > 2.0) {
    invalid(what + ".orientation",
            "norm " + std::to_string(norm) + " is not close to 1 (not a rotation)");
  }
  const Eigen::Quaterniond qn = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qn.toRotationMatrix();
  out.translation() = Eigen::Vector3d(p.x, p.y, p.z);
  return out;
}

}  // namespace

StampedEgoState fromEgoState(const msg::EgoState& m) {
  StampedEgoState e;
  e.stamp_s = validateStamp(m.header.stamp, "EgoState.header");
  e.pose_map = poseFrom(m.pose, "EgoState.pose");
  if (!std::isfinite(m.speed_mps) || m.speed_mps < 0.0) {
    invalid("EgoState.speed_mps", std::to_string(m.speed_mps) + " is not a finite value >= 0");
  }
  if (!std::isfinite(m.acceleration_mps2)) {
    invalid("EgoState.acceleration_mps2", "is not finite");
  }
  e.speed_mps = m.speed_mps;
  e.accel_mps2 = m.acceleration_mps2;
  return e;
}

StampedEgoState fromOdometry(const msg::Odometry& m, const OdometryFrames& frames) {
  StampedEgoState e;
  e.stamp_s = validateStamp(m.header.stamp, "Odometry.header");
  // A pose in another frame (odom, a local map) would place the ego wrongly on the lane map.
  if (str(m.header.frame_id) != frames.frame_id) {
    invalid("Odometry.header.frame_id",
            "'" + str(m.header.frame_id) + "' is not the configured '" + frames.frame_id + "'");
  }
  if (str(m.child_frame_id) != frames.child_frame_id) {
    invalid("Odometry.child_frame_id", "'" + str(m.child_frame_id) + "' is not the configured '" +
                                           frames.child_frame_id + "'");
  }
  e.pose_map = poseFrom(m.pose.pose, "Odometry.pose.pose");
  const double vx = m.twist.twist.linear.x;
  if (!std::isfinite(vx)) {
    invalid("Odometry.twist.twist.linear.x", "is not finite");
  }
  e.speed_mps = std::max(0.0, vx);
  e.accel_mps2 = 0.0;
  return e;
}

StampedRiskGrid fromGridMap(const msg::GridMap& m) {
  StampedRiskGrid out;
  out.stamp_s = validateStamp(m.header.stamp, "GridMap.header");
  out.frame_id = str(m.header.frame_id);
  const auto& info = m.info;
  if (!(std::isfinite(info.resolution) && info.resolution > 0.0)) {
    invalid("GridMap.info.resolution", std::to_string(info.resolution) + " is not a value > 0");
  }
  auto cells = [&](double length, const char* field) {
    if (!(std::isfinite(length) && length > 0.0)) {
      invalid(field, std::to_string(length) + " is not a value > 0");
    }
    const double n = std::round(length / info.resolution);
    if (std::abs(n * info.resolution - length) > 1e-6 * length || n > 1e5) {
      invalid(field, std::to_string(length) + " m is not a whole number of " +
                         std::to_string(info.resolution) + " m cells (up to 100000)");
    }
    return static_cast<int>(n);
  };
  const int size_x = cells(info.length_x, "GridMap.info.length_x");
  const int size_y = cells(info.length_y, "GridMap.info.length_y");
  const msg::Point& c = info.pose.position;
  if (!(std::isfinite(c.x) && std::isfinite(c.y))) {
    invalid("GridMap.info.pose.position", "is not finite");
  }
  const msg::Quaternion& q = info.pose.orientation;
  // srq reads axis-aligned maps only (as grid_map itself stores them: its pose is a position).
  if (!(std::abs(q.x) < 1e-6 && std::abs(q.y) < 1e-6 && std::abs(q.z) < 1e-6 &&
        std::abs(std::abs(q.w) - 1.0) < 1e-6)) {
    invalid("GridMap.info.pose.orientation", "is not the identity (a rotated map)");
  }
  if (m.outer_start_index != 0 || m.inner_start_index != 0) {
    invalid("GridMap.outer_start_index", "a circular-buffer shift (start indices not 0)");
  }
  if (m.layers._length != m.data._length) {
    invalid("GridMap.data", std::to_string(m.data._length) + " matrices for " +
                                std::to_string(m.layers._length) + " layers");
  }
  GridGeometry& g = out.layers.geometry;
  g.resolution_m = info.resolution;
  g.width = size_x;
  g.height = size_y;
  g.origin_m = Position2d(c.x - 0.5 * info.length_x, c.y - 0.5 * info.length_y);
  const std::size_t n = g.cellCount();
  for (std::uint32_t l = 0; l < m.layers._length; ++l) {
    const std::string name = str(m.layers._buffer[l]);
    std::vector<float>* dst = nullptr;
    if (name == grid_layers::kRisk) {
      dst = &out.layers.risk;
    } else if (name == grid_layers::kVehicleRisk) {
      dst = &out.layers.vehicle_risk;
    } else if (name == grid_layers::kPedestrianRisk) {
      dst = &out.layers.pedestrian_risk;
    } else {
      continue;
    }
    const std::string field = "GridMap.data[" + std::to_string(l) + "] (" + name + ")";
    const msg::Float32MultiArray& a = m.data._buffer[l];
    const auto& dim = a.layout.dim;
    if (dim._length != 2 || dim._buffer[0].size != static_cast<std::uint32_t>(size_y) ||
        dim._buffer[1].size != static_cast<std::uint32_t>(size_x) || a.layout.data_offset != 0) {
      invalid(field + ".layout", "is not the column-major " + std::to_string(size_x) + " x " +
                                     std::to_string(size_y) +
                                     " matrix of the info (dim [columns, rows], offset 0)");
    }
    if (a.data._length != n) {
      invalid(field + ".data",
              "has " + std::to_string(a.data._length) + " values, expected " + std::to_string(n));
    }
    // grid_map's column-major data[k] is raster cell N - 1 - k (toGridMap).
    dst->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      (*dst)[n - 1 - k] = a.data._buffer[k];
    }
  }
  if (out.layers.risk.empty() && !out.layers.hasClassLayers()) {
    invalid("GridMap.layers", "has no risk layer (risk, or vehicle_risk and pedestrian_risk)");
  }
  return out;
}

StampedRiskMapStop fromRiskMapStop(const msg::RiskMapStop& m) {
  StampedRiskMapStop out;
  out.stamp_s = validateStamp(m.header.stamp, "RiskMapStop.header");
  out.frame_id = str(m.header.frame_id);
  out.assessed = m.assessed;
  if (m.has_stop) {
    if (!(std::isfinite(m.x_m) && std::isfinite(m.y_m))) {
      invalid("RiskMapStop.x_m", "the stop point is not finite");
    }
    out.stop_m = Position2d(m.x_m, m.y_m);
  }
  return out;
}

std::vector<std::int64_t> fromRoute(const msg::Route& m) {
  validateStamp(m.header.stamp, "Route.header");
  if (m.lane_ids._length == 0) {
    invalid("Route.lane_ids", "is empty (a route names at least one lane)");
  }
  return {m.lane_ids._buffer, m.lane_ids._buffer + m.lane_ids._length};
}

void validateImage(const msg::Image& m) {
  validateStamp(m.header.stamp, "Image.header");
  const std::string enc = str(m.encoding);
  std::uint32_t pixel_bytes = 0;
  if (enc == "32FC1") {
    pixel_bytes = 4;
  } else if (enc == "rgb8" || enc == "bgr8") {
    pixel_bytes = 3;
  } else if (enc == "mono8") {
    pixel_bytes = 1;
  } else {
    invalid("Image.encoding", "'" + enc + "' is not one of 32FC1, rgb8, bgr8, mono8");
  }
  const std::uint64_t row = static_cast<std::uint64_t>(m.width) * pixel_bytes;
  if (m.step < row) {
    invalid("Image.step", std::to_string(m.step) + " is less than width " +
                              std::to_string(m.width) + " x " + std::to_string(pixel_bytes) +
                              " bytes (" + enc + ")");
  }
  requireBlockLength("Image.data", m.data._length, "bytes", "height", m.height, "step", m.step);
}

FloatGrid fromRiskImage(const msg::Image& m, const GridGeometry& geometry) {
  validateImage(m);
  if (str(m.encoding) != "32FC1") {
    // Appended, not "'" + str(...): GCC 12 at -O3 reports a false -Wrestrict inside
    // operator+(const char*, std::string&&).
    std::string message = "'";
    message.append(str(m.encoding)).append("', expected 32FC1 (raw risk)");
    invalid("Image.encoding", message);
  }
  if ((m.is_bigendian != 0) != kHostBigEndian) {
    invalid("Image.is_bigendian", "byte order differs from this host (not supported)");
  }
  if (m.width != static_cast<std::uint32_t>(geometry.width) ||
      m.height != static_cast<std::uint32_t>(geometry.height)) {
    invalid("Image.width/height", std::to_string(m.width) + " x " + std::to_string(m.height) +
                                      " differs from the grid's " + std::to_string(geometry.width) +
                                      " x " + std::to_string(geometry.height));
  }
  FloatGrid out = FloatGrid::zeros(geometry);
  const std::size_t row_bytes = static_cast<std::size_t>(geometry.width) * sizeof(float);
  if (row_bytes == 0) {
    return out;  // no pixels; the data buffer of an empty sequence may be null (no memcpy from it)
  }
  for (int r = 0; r < geometry.height; ++r) {
    std::memcpy(out.values.data() + static_cast<std::size_t>(geometry.height - 1 - r) *
                                        static_cast<std::size_t>(geometry.width),
                m.data._buffer + static_cast<std::size_t>(r) * m.step, row_bytes);
  }
  return out;
}

GridGeometry geometryOf(const msg::OccupancyGrid& m) {
  validateStamp(m.header.stamp, "OccupancyGrid.header");
  const nav_msgs_msg_dds__MapMetaData_& info = m.info;
  if (!std::isfinite(info.resolution) || info.resolution <= 0.0F) {
    invalid("OccupancyGrid.info.resolution",
            std::to_string(info.resolution) + " is not a finite value > 0");
  }
  const msg::Point& o = info.origin.position;
  if (!finite3(o.x, o.y, o.z)) {
    invalid("OccupancyGrid.info.origin.position", "is not finite");
  }
  const msg::Quaternion& q = info.origin.orientation;
  // Only axis-aligned grids (rasters use map-frame axes): orientation must be identity.
  if (!(std::abs(q.x) < 1e-6 && std::abs(q.y) < 1e-6 && std::abs(q.z) < 1e-6 &&
        std::abs(std::abs(q.w) - 1.0) < 1e-6)) {
    invalid("OccupancyGrid.info.origin.orientation", "is not the identity (rotated grid)");
  }
  if (info.width > static_cast<std::uint32_t>(std::numeric_limits<int>::max()) ||
      info.height > static_cast<std::uint32_t>(std::numeric_limits<int>::max())) {
    invalid("OccupancyGrid.info.width/height", "too large");
  }
  requireBlockLength("OccupancyGrid.data", m.data._length, "cells", "width", info.width, "height",
                     info.height);
  GridGeometry g;
  g.origin_m = Position2d(o.x, o.y);
  g.resolution_m = static_cast<double>(info.resolution);
  g.width = static_cast<int>(info.width);
  g.height = static_cast<int>(info.height);
  return g;
}

VisibilityGrid fromOccupancyGrid(const msg::OccupancyGrid& m) {
  VisibilityGrid grid;
  grid.geometry = geometryOf(m);
  grid.cells.resize(grid.geometry.cellCount());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    const std::int8_t v = m.data._buffer[i];
    if (v > 100 || v < -1) {
      invalid("OccupancyGrid.data[" + std::to_string(i) + "]",
              std::to_string(v) + " is outside -1..100");
    }
    // map_server thresholds, as mapping::fromOccupancyGridData.
    grid.cells[i] = v < 0    ? CellState::kOccluded
                    : v < 20 ? CellState::kVisible
                    : v < 65 ? CellState::kOccluded
                             : CellState::kOccupied;
  }
  return grid;
}

}  // namespace srq::dds

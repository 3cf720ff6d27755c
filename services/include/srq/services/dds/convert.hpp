#pragma once
// Conversions between srq value types and the DDS messages, with validation at the boundary.
// Every from*() checks the message against its documented layout and throws ValidationError
// naming the offending field ("PointCloud2.row_step: ..."); BoundaryGuard (boundary.hpp) turns
// that into one log line and a counter, so a service keeps serving.
//
// Image conventions: rasters are row-major with row 0 at the smallest y; images
// are flipped so that image row 0 is the raster's top row (largest y), +y up, as image export and
// map_server PGMs. The risk image has exactly the geometry of the rt/visibility OccupancyGrid with
// the same header.stamp (an Image carries no geometry of its own).

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "srq/base/grid.hpp"
#include "srq/base/point_cloud.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/route_sampling.hpp"
#include "srq/services/dds/messages.hpp"
#include "srq/services/point_field.hpp"

namespace srq::dds {

/// nav_msgs/OccupancyGrid cell values srq writes.
inline constexpr std::int8_t kGridOccluded = -1;
inline constexpr std::int8_t kGridVisible = 0;
inline constexpr std::int8_t kGridOccupied = 100;

/// The ego state as it crosses DDS: a full 3D pose (T_map_ego) plus longitudinal motion.
struct StampedEgoState {
  double stamp_s = 0.0;                                        ///< [s]
  Eigen::Isometry3d pose_map = Eigen::Isometry3d::Identity();  ///< T_map_ego
  double speed_mps = 0.0;                                      ///< [m/s], >= 0
  double accel_mps2 = 0.0;                                     ///< [m/s^2]

  /// The planar state risk/ uses: position, yaw (heading of the body x axis), speed, accel.
  risk::EgoState toRiskEgo() const;
};

/// A point cloud as it crosses DDS: points in the cloud's own frame.
struct StampedCloud {
  HeaderValue header;
  srq::PointCloud cloud;
  std::size_t dropped_non_finite = 0;  ///< points with a NaN/Inf coordinate, dropped
};

// ---- validation of common parts ------------------------------------------------------------

/// [s] of a header stamp. @throws ValidationError "<what>.stamp.nanosec: ..." if nanosec >= 1e9
/// or sec < 0.
double validateStamp(const msg::Time& stamp, const std::string& what);

// ---- outgoing --------------------------------------------------------------------------------

/// Raw risk as sensor_msgs/Image 32FC1 (host byte order, step = 4 width), rows flipped (+y up).
/// @throws InvalidArgument if values.size() != geometry.cellCount().
ImageMessage toRiskImage(const FloatGrid& risk, const HeaderValue& header);

/// An 8-bit RGB picture (row 0 = top row, 3 bytes per pixel, no padding) as Image rgb8.
/// @throws InvalidArgument if rgb.size() != 3 width height.
ImageMessage toRgbImage(std::uint32_t width, std::uint32_t height,
                        std::span<const std::uint8_t> rgb, const HeaderValue& header);

/// Visibility as nav_msgs/OccupancyGrid: -1 occluded, 0 visible, 100 occupied; row 0 = smallest
/// y (no flip); origin = cell (0,0)'s corner, identity orientation, z 0.
OccupancyGridMessage toOccupancyGrid(const VisibilityGrid& grid, const HeaderValue& header);

/// Layer names of the rt/occlusion_risk/grid GridMap (docs/grid_map.md).
namespace grid_layers {
inline constexpr const char* kVisibility = "visibility";           ///< 1 visible free, else 0
inline constexpr const char* kOccupied = "occupied";               ///< 1 occupied, else 0
inline constexpr const char* kRisk = "risk";                       ///< the RiskMap value
inline constexpr const char* kVehicleRisk = "vehicle_risk";        ///< phantom vehicles' share
inline constexpr const char* kPedestrianRisk = "pedestrian_risk";  ///< phantom pedestrians'
/// Occlusion memory on: 1 where a phantom vehicle can still be (tracked raster OCCLUDED), else 0
inline constexpr const char* kPhantomVehicleSpace = "phantom_vehicle_space";
/// Occlusion memory on: 1 where a phantom pedestrian can still be, else 0
inline constexpr const char* kPhantomPedestrianSpace = "phantom_pedestrian_space";
}  // namespace grid_layers

/// The occlusion memory's tracked rasters (services::FrameMemory::vehicle / pedestrian), both or
/// neither, on the raster's geometry.
struct TrackedRasters {
  const VisibilityGrid* vehicle = nullptr;
  const VisibilityGrid* pedestrian = nullptr;
};

/// Visibility and risk (same geometry) as one grid_map_msgs/GridMap with layers visibility,
/// occupied (both 0 = occluded) and risk; no basic layers (every cell is valid, an occluded cell
/// included: that is where the risk is). The map is centred on the raster, identity orientation;
/// grid_map index (0, 0) is the cell of largest x and y, rows run along -x and columns along -y,
/// so with column-major storage data[k] is raster cell N - 1 - k (N = cells).
/// With `vehicle_risk` and `pedestrian_risk` (both or neither; the RiskMap's classes apart,
/// risk::paintRiskLayers) the layers vehicle_risk and pedestrian_risk follow; with `tracked`
/// (the occlusion memory on) then phantom_vehicle_space and phantom_pedestrian_space: 1 where the
/// tracked raster is OCCLUDED, i.e. where a phantom can still be. An occluded cell (visibility 0,
/// occupied 0) whose phantom layer is 0 is one the memory cleared: seen empty recently enough
/// that no phantom can have reached it since.
/// @throws InvalidArgument if the geometries or sizes differ, or only one tracked raster is given.
GridMapMessage toGridMap(const VisibilityGrid& visibility, const FloatGrid& risk,
                         const HeaderValue& header, const FloatGrid* vehicle_risk = nullptr,
                         const FloatGrid* pedestrian_risk = nullptr,
                         const TrackedRasters& tracked = {});

/// The two class risk layers cropped to `window` (risk::routeSamplingWindow: the cells a planner
/// on the route reads) as a grid_map_msgs/GridMap with layers vehicle_risk and pedestrian_risk,
/// laid out as toGridMap() lays out the whole raster (centre and lengths of the window; data[k]
/// is window cell N - 1 - k). A tenth of the whole map's bytes on the bundled sample: the
/// planner's input on rt/occlusion_risk/route_grid (docs/grid_map.md).
/// @throws InvalidArgument if the geometries or sizes differ or the window is empty.
GridMapMessage toRouteGridMap(const FloatGrid& vehicle_risk, const FloatGrid& pedestrian_risk,
                              const CellWindow& window, const HeaderValue& header);

/// The risk as a nav_msgs/OccupancyGrid costmap on the raster's geometry (as toOccupancyGrid):
/// cost = ceil(100 risk / full_scale_risk) capped at 100 where risk > 0 (a non-finite risk is
/// 100), so any risk costs at least 1; where risk is 0: -1 (unknown) in occluded cells, 0 in
/// visible and occupied ones.
/// @throws InvalidArgument if the geometries or sizes differ or full_scale_risk is not > 0.
OccupancyGridMessage toRiskCostmap(const FloatGrid& risk, const VisibilityGrid& visibility,
                                   double full_scale_risk, const HeaderValue& header);

/// A cloud as PointCloud2: one row, float32 fields x, y, z (+ intensity if the cloud has it),
/// host byte order, dense.
PointCloud2Message toPointCloud2(const srq::PointCloud& cloud, const HeaderValue& header);

/// The ego state message (frame "map" unless header.frame_id says otherwise).
EgoStateMessage toEgoStateMessage(const StampedEgoState& ego, const std::string& frame_id);

// ---- incoming (validated) --------------------------------------------------------------------

/// PointCloud2 -> cloud. Fields x, y, z are found by name and must be FLOAT32 with count >= 1;
/// "intensity" is read when it is FLOAT32. Points with a non-finite coordinate are dropped and
/// counted.
/// @throws ValidationError naming the field: missing x/y/z, wrong datatype, field past
/// point_step, row_step < width * point_step, data size != height * row_step, big-endian data,
/// bad stamp.
StampedCloud fromPointCloud2(const msg::PointCloud2& m);

/// EgoState message -> value. The orientation is normalised.
/// @throws ValidationError naming the field: NaN/Inf position, orientation or speed, a
/// quaternion of norm outside [0.5, 2], negative speed, bad stamp.
StampedEgoState fromEgoState(const msg::EgoState& m);

/// The frames an Odometry ego input must carry (services::OdometryInputOptions).
struct OdometryFrames {
  std::string frame_id = "map";              ///< header.frame_id: the frame of the pose
  std::string child_frame_id = "base_link";  ///< the vehicle frame (pose target, twist frame)
};

/// nav_msgs/Odometry -> ego state: the pose places child_frame_id in header.frame_id (T_map_ego),
/// speed = max(0, twist.twist.linear.x) (REP 105: the twist is in the child frame; srq plans
/// forward motion only, so a reversing vehicle plans from standstill), acceleration 0 (Odometry
/// carries none). The orientation is normalised; covariances are not read.
/// @throws ValidationError naming the field: header.frame_id or child_frame_id other than
/// `frames`, NaN/Inf position, orientation or twist.linear.x, a quaternion of norm outside
/// [0.5, 2], bad stamp.
StampedEgoState fromOdometry(const msg::Odometry& m, const OdometryFrames& frames);

/// A risk map received as a GridMap.
struct StampedRiskGrid {
  double stamp_s = 0.0;
  std::string frame_id;         ///< header.frame_id (the receiver checks it against its own)
  risk::RiskGridLayers layers;  ///< raster order (row-major from the corner of smallest x, y)
};

/// grid_map_msgs/GridMap -> risk layers (`risk`, and `vehicle_risk` + `pedestrian_risk` when
/// both are present; other layers are ignored), undoing toGridMap()'s layout (docs/grid_map.md).
/// Values are not checked here (risk::validateRiskGrid does).
/// @throws ValidationError naming the field: bad stamp, resolution or lengths not finite and > 0
/// or not a whole number of cells, a non-finite centre, a rotated map (orientation not
/// identity), a circular-buffer shift (start indices not 0), layers and data differing in number,
/// a layer's layout other than 2 dims (size_y columns, size_x rows, offset 0) or its data size,
/// no risk layer.
StampedRiskGrid fromGridMap(const msg::GridMap& m);

/// The stop message of a risk map, as received.
struct StampedRiskMapStop {
  double stamp_s = 0.0;
  std::string frame_id;
  bool assessed = true;
  std::optional<Position2d> stop_m;  ///< [m] the stop point, if there is one
};

/// srq RiskMapStop -> value. @throws ValidationError naming the field: bad stamp, non-finite
/// stop point (when has_stop).
StampedRiskMapStop fromRiskMapStop(const msg::RiskMapStop& m);

/// srq Route -> lane ids. Whether they form a route of the loaded lane map is the service's
/// check (Route::build).
/// @throws ValidationError naming the field: no lane ids, bad stamp.
std::vector<std::int64_t> fromRoute(const msg::Route& m);

/// Checks an image's sizes: known encoding (32FC1, rgb8, bgr8, mono8), step >= width x channels x
/// bytes per channel, data size == height x step.
/// @throws ValidationError naming the field.
void validateImage(const msg::Image& m);

/// A 32FC1 image -> float raster of `geometry` (rows flipped back, row 0 = smallest y).
/// @throws ValidationError if the encoding is not 32FC1, sizes differ from geometry, or the
/// image is invalid (validateImage).
FloatGrid fromRiskImage(const msg::Image& m, const GridGeometry& geometry);

/// OccupancyGrid -> visibility raster with map_server's thresholds (as
/// mapping::fromOccupancyGridData): -1 occluded, [0, 19] visible (free_thresh 0.196), [20, 64]
/// occluded (unknown), [65, 100] occupied (occupied_thresh 0.65).
/// @throws ValidationError naming the field: width x height != data size, resolution not finite
/// and > 0, origin not finite, a rotated origin, values above 100 or below -1.
VisibilityGrid fromOccupancyGrid(const msg::OccupancyGrid& m);

/// The grid geometry of an OccupancyGrid (validated as fromOccupancyGrid does).
GridGeometry geometryOf(const msg::OccupancyGrid& m);

}  // namespace srq::dds

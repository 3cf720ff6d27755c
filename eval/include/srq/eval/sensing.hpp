#pragma once
// The ego's perception in the simulator: the visibility raster the risk stage sees and which
// agents are detected. Two modes:
//  * lidar: rays against every shape (simulateLidar) -> point cloud -> the real mapping stage
//    (mapping::MappingPipeline: preprocessing, OctoMap fusion, visibility raster);
//  * fast: the footprints of the shapes the ego can know about are rasterised straight into the
//    same mapping::computeVisibility() ray caster.

#include <memory>
#include <vector>

#include "srq/base/grid.hpp"
#include "srq/eval/options.hpp"
#include "srq/eval/shapes.hpp"

namespace srq::mapping {
struct MappingOptions;
}

namespace srq::eval {

/// The shapes present at one instant.
struct WorldShapes {
  std::vector<ConvexPrism> statics;  ///< occluders and scripted vehicles (always known)
  std::vector<ConvexPrism> agents;   ///< occluded agents currently in the world
};

struct SensingResult {
  VisibilityGrid grid;          ///< lidar mode: the pedestrian raster; fast mode: the one raster
  VisibilityGrid grid_vehicle;  ///< lidar mode: the vehicle raster; fast mode: empty
  std::vector<bool> agent_detected;  ///< one per WorldShapes::agents
  std::size_t lidar_points = 0;      ///< returns of the scan (lidar mode)
};

/// Marks cells of `footprint` (row-major over geometry) that a convex polygon overlaps
/// (conservative: every cell the polygon touches, computed per row from the polygon's x-extent
/// inside the row's y band).
void rasterizeConvex(const GridGeometry& geometry, const std::vector<Position2d>& polygon,
                     std::vector<std::uint8_t>& footprint);

/// Line of sight in 2D from the sensor to any of the agent footprint's corners, edge midpoints or
/// centre within range_m, not blocked by a static shape at least min_block_height_m high.
bool agentInLineOfSight(const ConvexPrism& agent, const std::vector<ConvexPrism>& statics,
                        const Position2d& sensor_xy_m, double range_m, double min_block_height_m);

/// A sensor for one run. Lidar mode keeps the mapping pipeline's fused map between frames.
class Sensor {
 public:
  /// @param mapping options of the real mapping stage (lidar mode; its visibility raster size and
  ///        resolution are overridden by `options`)
  Sensor(const SensingOptions& options, const mapping::MappingOptions& mapping);
  ~Sensor();
  Sensor(Sensor&& other) noexcept;
  Sensor& operator=(Sensor&& other) noexcept;
  Sensor(const Sensor&) = delete;  // owns a mapping pipeline (OctoMap); one per run
  Sensor& operator=(const Sensor&) = delete;

  /// Senses the world from the lidar at `sensor_m` (map frame, z = height) on an ego heading
  /// yaw_rad whose centre is at ego_xy_m.
  SensingResult sense(const WorldShapes& world, const Position3d& sensor_m,
                      const Position2d& ego_xy_m, double yaw_rad);

  /// The fast mode's raster geometry around a sensor position (origin snapped to the
  /// resolution lattice so that static footprints rasterise identically from frame to frame).
  GridGeometry fastGeometry(const Position2d& sensor_xy_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::eval

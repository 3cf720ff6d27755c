#pragma once
// The inputs of one risk assessment bundled with the geometry every stage shares: the ego's route
// s, the route corridor index and each lane's centerline sampled against the visibility raster.
// Built once per frame, then passed to the stage functions (nodes, zones, profile).

#include <memory>

#include "srq/base/grid.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_options.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk {

/// A frame's inputs plus shared precomputation. Holds references: map, route, grids and options
/// must outlive it. Lane samples are computed lazily (a stage touching a lane far from the ego
/// samples it on first use), so a RiskScene must not be shared between threads.
class RiskScene {
 public:
  /// `grid` is the raster the vehicle stages read (nodes, dynamic PVS, baselines' lane runs);
  /// `pedestrian_grid`, when given, the one the pedestrian zones read (a raster for a smaller
  /// target, mapping::MappingFrameResult::visibility); nullptr = `grid` for both.
  /// @throws InvalidArgument if options.IsValid() fails (message names the field), or if a
  ///         grid's cell count does not match its geometry.
  RiskScene(const LaneMap& map, const Route& route, const VisibilityGrid& grid, const EgoState& ego,
            const RiskOptions& options, const VisibilityGrid* pedestrian_grid = nullptr);
  ~RiskScene();
  RiskScene(RiskScene&& other) noexcept;
  RiskScene& operator=(RiskScene&& other) noexcept;
  RiskScene(const RiskScene&) = delete;
  RiskScene& operator=(const RiskScene&) = delete;

  const LaneMap& map() const;
  const Route& route() const;
  const VisibilityGrid& grid() const;
  /// The pedestrian zones' raster (grid() unless the scene was given one).
  const VisibilityGrid& pedestrianGrid() const;
  const EgoState& ego() const;
  const RiskOptions& options() const;

  /// [m] route s of the ego (projection of its position onto the route path).
  double egoRouteS_m() const;
  /// [m] length of the ego's forward reachable set along the route over T_pred:
  /// v T + a_max T^2 / 2 (paper IV-A-2).
  double egoReach_m() const;
  /// [m] filter distance ahead of the ego (RiskOptions::filterDistance_m at the ego speed).
  double filterDistance_m() const;

  /// Implementation detail shared by the stage sources in risk/src.
  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::risk

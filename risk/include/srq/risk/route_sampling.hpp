#pragma once
// The route risk profile from a georeferenced risk raster: what a consumer of the risk map (the
// planner service reading rt/occlusion_risk/grid) computes instead of receiving the profile from
// the producer. Pure functions over value types; docs/route_sampling.md explains the sampling
// (resolution, interpolation, corridor) and how close it comes to the assessed profile.

#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/base/polyline.hpp"
#include "srq/risk/risk_result.hpp"

namespace srq::risk {

/// A risk raster as a consumer receives it, on one grid geometry (row-major as GridGeometry). A
/// producer that separates the classes fills `vehicle_risk` and `pedestrian_risk` (the units of
/// RouteRiskProfile's fields, docs/risk_units.md); one that does not fills only `risk`.
struct RiskGridLayers {
  GridGeometry geometry;
  std::vector<float> vehicle_risk;     ///< [m^2/s] phantom vehicle field r(s, d); empty = absent
  std::vector<float> pedestrian_risk;  ///< [m^3/s per m] phantom pedestrian lines; empty = absent
  std::vector<float> risk;             ///< the sum of both; read only without the class layers

  /// Both class layers are present.
  bool hasClassLayers() const { return !vehicle_risk.empty() && !pedestrian_risk.empty(); }
};

/// How a value between cell centres is read.
enum class GridInterpolation {
  /// The cell containing the point (the painted field at a point <= resolution / sqrt(2) away).
  kNearest,
  /// Bilinear between the four surrounding cell centres (smooth, but averages a set's edge with
  /// the zeros outside it, i.e. lowers the risk where the field drops to 0).
  kBilinear,
};

/// "nearest" / "bilinear".
const char* toString(GridInterpolation i);

/// Parameters of sampleRouteRisk().
struct RouteSamplingOptions : Validatable<RouteSamplingOptions> {
  /// [m] spacing of the route samples from s = 0 (the assessed profile's risk.route_step_m, so
  /// clusters and r_c = sum r_k ds_k come out on the same grid; 0.5 m).
  double step_m = 0.5;
  /// [m] half-width of the ego's corridor: each route sample is the maximum over lateral offsets
  /// in [-w, w] (every half cell and at +-w). Default 0.1 m, half a cell of the shipped 0.2 m
  /// raster: on the route line alone (w = 0) a route point whose cell centre lies just outside
  /// a set's edge reads 0 where the field is not (on the bundled sample one sample lost 91
  /// m^2/s); half a cell to each side reads the neighbour across and stays within 2 % of the
  /// assessed profile (docs/route_sampling.md). The field already carries the phantom's lateral
  /// spread w(d), so a wider corridor is for an ego off the route centre: more risk, never less.
  double corridor_half_width_m = 0.1;
  /// Default kNearest: reproduces the painted field at cell centres and never averages risk
  /// away at a set's edge (docs/route_sampling.md).
  GridInterpolation interpolation = GridInterpolation::kNearest;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Checks a raster before it is sampled: geometry (width, height > 0, finite origin, resolution
/// > 0), layer sizes (each present layer has geometry.cellCount() values; `risk` or both class
/// layers present) and values (finite and >= 0).
/// @throws ValidationError naming the layer and, for a value, its cell (x, y).
void validateRiskGrid(const RiskGridLayers& grid);

/// The route risk profile sampled from `grid` along `path` on s = 0, step, ... (as
/// computeRouteProfile lays it out: floor(length / step) + 1 samples). With both class layers
/// each class is sampled from its own layer; with only `risk`, that layer is taken as both the
/// vehicle and the pedestrian share (each law then sees at least its own class's risk, so its
/// limit is never higher: conservative). `risk` of the result is vehicle + pedestrian.
/// Does not validate the values (validateRiskGrid does).
/// @param covered nullptr: a sample whose corridor leaves the grid is an error (a consumer that
///        has nothing but the map: what it does not cover is unknown). Otherwise it receives one
///        entry per sample, false where the corridor leaves the grid; such a sample reads 0 and
///        the caller supplies its value (the frame pipeline: its own assessed profile).
/// @throws InvalidArgument if the options are invalid or the path is empty; ValidationError if a
///         sample (with its corridor) lies outside the grid and `covered` is nullptr, naming its
///         route s and position.
RouteRiskProfile sampleRouteRisk(const RiskGridLayers& grid, const Polyline& path,
                                 const RouteSamplingOptions& options,
                                 std::vector<bool>* covered = nullptr);

/// The cells of a raster of geometry `grid` that sampleRouteRisk() reads along `path` with
/// `options` (each corridor point's cell and the centres bilinear reads around it), widened by
/// `margin_m` (for a consumer with a wider corridor) and clipped to the grid. Layers cropped to
/// it (cropGrid) sample to the same profile as the whole raster, and leave the route uncovered
/// exactly where the whole raster does: what a producer sends a planner on this route
/// (rt/occlusion_risk/route_grid, docs/grid_map.md). Empty if the corridor misses the grid.
/// @throws InvalidArgument if the options are invalid, the path is empty or margin_m < 0.
CellWindow routeSamplingWindow(const GridGeometry& grid, const Polyline& path,
                               const RouteSamplingOptions& options, double margin_m = 0.0);

}  // namespace srq::risk

#pragma once
// Scene generators shared by the risk tests and benchmarks: lanes, routes and visibility rasters
// built by hand (axis-aligned occluders, exact 2D ray casting), so expected nodes, PVS intervals
// and risks can be computed on paper.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "srq/base/grid.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk::test {

/// A city of tiles x tiles copies of `base`, 1 km apart along x and y, each with fresh lane ids
/// (offset by 10^9 per copy, links likewise): a map whose size grows while the lanes around any
/// one place stay those of `base`.
inline LaneMap tiledCity(const LaneMap& base, int tiles) {
  std::vector<Lane> lanes;
  const LaneId stride = 1000000000;
  for (int i = 0; i < tiles; ++i) {
    for (int j = 0; j < tiles; ++j) {
      const LaneId offset = stride * (i * tiles + j);
      const Position2d shift(1000.0 * i, 1000.0 * j);
      for (Lane lane : base.lanes()) {
        std::vector<Position2d> pts = lane.centerline.points();
        for (Position2d& q : pts) {
          q += shift;
        }
        lane.centerline = Polyline(pts);
        lane.id += offset;
        for (LaneId& k : lane.successors) {
          k += offset;
        }
        for (LaneId& k : lane.predecessors) {
          k += offset;
        }
        lanes.push_back(std::move(lane));
      }
    }
  }
  return LaneMap(std::move(lanes));
}

/// An axis-aligned occupied rectangle [m] (building, parked or lead vehicle).
struct Box {
  double x0, y0, x1, y1;
  bool contains(const Position2d& p) const {
    return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
  }
  /// Slab test: does the segment a->b touch the box?
  bool hitBySegment(const Position2d& a, const Position2d& b) const {
    double t0 = 0.0;
    double t1 = 1.0;
    const Vector2d d = b - a;
    const std::array<double, 2> lo = {x0, y0};
    const std::array<double, 2> hi = {x1, y1};
    for (int k = 0; k < 2; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (a[k] < lo[k] || a[k] > hi[k]) {
          return false;
        }
        continue;
      }
      double ta = (lo[k] - a[k]) / d[k];
      double tb = (hi[k] - a[k]) / d[k];
      if (ta > tb) {
        std::swap(ta, tb);
      }
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) {
        return false;
      }
    }
    return true;
  }
};

/// The visibility raster a sensor at `sensor` sees: a cell is OCCUPIED when its centre lies in a
/// box, OCCLUDED when the segment from the sensor to its centre touches a box or the centre is
/// beyond range_m, VISIBLE otherwise.
inline VisibilityGrid rayCastGrid(const GridGeometry& g, const Position2d& sensor,
                                  const std::vector<Box>& boxes, double range_m = 200.0) {
  VisibilityGrid grid = VisibilityGrid::filled(g, CellState::kVisible);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const CellIndex c(x, y);
      const Position2d p = g.cellCenter(c);
      CellState s = CellState::kVisible;
      if ((p - sensor).norm() > range_m) {
        s = CellState::kOccluded;
      }
      for (const Box& b : boxes) {
        if (b.contains(p)) {
          s = CellState::kOccupied;
          break;
        }
        if (s == CellState::kVisible && b.hitBySegment(sensor, p)) {
          s = CellState::kOccluded;
        }
      }
      grid.at(c) = s;
    }
  }
  return grid;
}

/// Sets every cell whose centre lies in `box` to `state`.
inline void fillBox(VisibilityGrid& grid, const Box& box, CellState state) {
  const GridGeometry& g = grid.geometry;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (box.contains(g.cellCenter(CellIndex(x, y)))) {
        grid.at(CellIndex(x, y)) = state;
      }
    }
  }
}

inline Lane makeLane(LaneId id, std::vector<Position2d> pts, std::vector<LaneId> successors = {},
                     double width_m = 3.5) {
  Lane l;
  l.id = id;
  l.centerline = Polyline(std::move(pts));
  l.width_m = width_m;
  l.successors = std::move(successors);
  return l;
}

/// A grid with origin (x0, y0), resolution 0.25 m, covering [x0, x1] x [y0, y1].
inline GridGeometry gridOver(double x0, double y0, double x1, double y1, double res = 0.25) {
  GridGeometry g;
  g.origin_m = Position2d(x0, y0);
  g.resolution_m = res;
  g.width = static_cast<int>(std::lround((x1 - x0) / res));
  g.height = static_cast<int>(std::lround((y1 - y0) / res));
  return g;
}

/// Everything one assessment needs.
struct Scene {
  LaneMap map;
  Route route;
  VisibilityGrid grid;
  EgoState ego;
  RiskOptions options;
};

inline EgoState egoAt(double x, double y, double speed_mps) {
  EgoState e;
  e.position_m = Position2d(x, y);
  e.speed_mps = speed_mps;
  return e;
}

// T-junction with a building hiding the side road (all distances in m; ego sensor at (0, 0)).
//
//   y=50        | 4 |   lane 4 (20,50)->(20,30), successor 2
//               | v |
//   y=30  ##### | 2 |   lane 2 (20,30)->(20,0), successor 3 (right turn into the main road)
//         ##### | v |
//         ##### |   |   building x in [5,17], y in [3,30]
//   y=3.5 ----- node (side lane leaves the building's shadow: ray through corner (17,3))
//   y=0   E=====1=======+=========3==========>   route: lane 1 (-10,0)->(20,0), lane 3 ->(60,0)
//         x=0           x=20
//
// Expected: node on lane 2 at s = 26.5 (y = 3.5, the first cell edge in light), conflict at
// y = 1.75 (route corridor edge, route s = 30), dynamic PVS [s_s, s_e] = [26.5 - (v T - 1.75),
// 26.5] in lane 2's frame, reaching into lane 4 when v T - 1.75 > 26.5.
inline Scene tJunctionScene(double ego_speed_mps = 5.0) {
  std::vector<Lane> lanes;
  lanes.push_back(makeLane(1, {{-10, 0}, {20, 0}}, {3}));
  lanes.push_back(makeLane(3, {{20, 0}, {60, 0}}));
  lanes.push_back(makeLane(2, {{20, 30}, {20, 0}}, {3}));
  lanes.push_back(makeLane(4, {{20, 50}, {20, 30}}, {2}));
  Scene s{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), egoAt(0, 0, ego_speed_mps),
          RiskOptions()};
  s.route = Route::build(s.map, {1, 3});
  s.grid = rayCastGrid(gridOver(-15, -15, 65, 55), Position2d(0, 0), {{5, 3, 17, 30}});
  return s;
}

// Same building, but the side lane flows away from the route (no links to it):
//
//   y=40        | ^ |   lane 2 (20,3)->(20,40), driving +y, away from the main road
//         ##### | 2 |
//         ##### |   |   building x in [5,17], y in [3,30]
//   y=0   E=========1====================>   route: lane 1 (-10,0)->(60,0)
//
// Expected: the node on lane 2 is irrelevant; no PVS, no vehicle risk.
inline Scene sideLaneAwayScene() {
  std::vector<Lane> lanes;
  lanes.push_back(makeLane(1, {{-10, 0}, {60, 0}}));
  lanes.push_back(makeLane(2, {{20, 3}, {20, 40}}));
  Scene s{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), egoAt(0, 0, 5.0), RiskOptions()};
  s.route = Route::build(s.map, {1});
  s.grid = rayCastGrid(gridOver(-15, -15, 65, 45), Position2d(0, 0), {{5, 3, 17, 30}});
  return s;
}

// Ego lane hidden behind a lead vehicle, the road bending left behind it:
//
//                          /  lane 2 (20,0)->(40,20)
//                         * node (25,5): the lane leaves the truck's shadow |y| <= x/5
//   y=0   E====[TRUCK]===/    lane 1 (-10,0)->(20,0); truck x in [5,10], y in [-1,1]
//         x=0  5    10   20
//
// Expected: one static node at route s = 30 + 5 sqrt(2) = 37.07 (inside the ego's FRS for
// v = 8 m/s: 24 + 9 = 33 m ahead of s_ego = 10); it is the static PVS (stop point).
inline Scene leadVehicleScene(double ego_speed_mps = 8.0) {
  std::vector<Lane> lanes;
  lanes.push_back(makeLane(1, {{-10, 0}, {20, 0}}, {2}));
  lanes.push_back(makeLane(2, {{20, 0}, {40, 20}}));
  Scene s{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), egoAt(0, 0, ego_speed_mps),
          RiskOptions()};
  s.route = Route::build(s.map, {1, 2});
  s.grid = rayCastGrid(gridOver(-15, -15, 45, 25), Position2d(0, 0), {{5, -1, 10, 1}});
  return s;
}

// Street parking on the right with a gap (sidewalk beyond y = -3.75):
//
//   y=0    E==========================1==========================>  route (-10,0)->(60,0)
//   y=-2        [ A ]            gap            [ B ][ C ]
//   y=-3.75     5   10                          22 27 28 33
//             ..... shadow behind the cars: phantom pedestrians ......
//
// Expected: pedestrian lines on the right only, between the ego (s = 10) and the filter distance
// (40 m at 8 m/s), with occluded runs from about 3.8 m off the route outward (v_ped T = 5 m);
// inside the gap the sidewalk is partly visible, so runs start farther out.
inline Scene streetParkingScene() {
  std::vector<Lane> lanes;
  lanes.push_back(makeLane(1, {{-10, 0}, {60, 0}}));
  Scene s{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), egoAt(0, 0, 8.0), RiskOptions()};
  s.route = Route::build(s.map, {1});
  s.grid = rayCastGrid(gridOver(-15, -15, 65, 15), Position2d(0, 0),
                       {{5, -3.75, 10, -2}, {22, -3.75, 27, -2}, {28, -3.75, 33, -2}});
  return s;
}

// A crossing lane hidden by a building whose occlusion grows with `scale` (benchmark scaling):
// building x in [5, 17], y in [3, 3 + 27 scale]; side lane 2 from y = 30 scale down to the route,
// crossing it (lane 5 continues to y = -30). More scale: longer occluded lanes, bigger occluder.
inline Scene scaledCrossingScene(double scale) {
  const double top = 30.0 * scale;
  std::vector<Lane> lanes;
  lanes.push_back(makeLane(1, {{-10, 0}, {60, 0}}));
  lanes.push_back(makeLane(2, {{20, top}, {20, 0}}, {5}));
  lanes.push_back(makeLane(5, {{20, 0}, {20, -30}}));
  lanes.push_back(makeLane(6, {{35, top}, {35, 0}}, {7}));
  lanes.push_back(makeLane(7, {{35, 0}, {35, -30}}));
  Scene s{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), egoAt(0, 0, 5.0), RiskOptions()};
  s.route = Route::build(s.map, {1});
  s.grid = rayCastGrid(gridOver(-15, -35, 65, top + 5), Position2d(0, 0),
                       {{5, 3, 17, 3 + 27 * scale}, {23, 3, 32, 3 + 27 * scale}});
  return s;
}

// One side lane whose whole hidden stretch can reach the route, so the particle stretch and the
// SRQ PVS coincide:
//
//   y=20  ##### | 2 |   lane 2 (20,20)->(20,0), successor 3; hidden for y >= 3.5
//         ##### | v |   building x in [5,17], y in [3,30]
//   y=0   E=====1=======+=====3=====>   route 1 -> 3
//
// SRQ: PVS [0, 16.5] (16.5 <= 37.5 - 1.75). Particles: the same stretch, N_k particles.
inline Scene singlePvsScene() {
  std::vector<Lane> lanes;
  lanes.push_back(makeLane(1, {{-10, 0}, {20, 0}}, {3}));
  lanes.push_back(makeLane(3, {{20, 0}, {60, 0}}));
  lanes.push_back(makeLane(2, {{20, 20}, {20, 0}}, {3}));
  Scene s{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), egoAt(0, 0, 5.0), RiskOptions()};
  s.route = Route::build(s.map, {1, 3});
  s.grid = rayCastGrid(gridOver(-15, -15, 65, 35), Position2d(0, 0), {{5, 3, 17, 30}});
  s.options.pedestrians_enabled = false;
  return s;
}

}  // namespace srq::risk::test

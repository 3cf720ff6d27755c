// Occlusion memory (risk/occlusion_memory.hpp): soundness against random hidden agents, the
// regrowth of a re-occluded lane stretch computed by hand, and every reset rule restoring the
// memoryless result bit for bit.
#include "srq/risk/occlusion_memory.hpp"

#include <gtest/gtest.h>

#include <random>

#include "risk/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::risk {
namespace {

using test::Box;
using test::fillBox;
using test::gridOver;
using test::makeLane;

// Side lane A (id 2) from (20, 60) down to (20, 0) (lane s = 60 - y), into the route lane 3
// along y = 0; route lane 1 from (-10, 0) to (20, 0). Ego at (0, 0), standing.
struct SideLane {
  LaneMap map;
  Route route;
  EgoState ego;
  GridGeometry g = gridOver(-15, -15, 65, 65, 0.2);
  RiskOptions risk;
  OcclusionMemoryOptions opt;
  SideLane() {
    std::vector<Lane> lanes;
    lanes.push_back(makeLane(1, {{-10, 0}, {20, 0}}, {3}));
    lanes.push_back(makeLane(3, {{20, 0}, {60, 0}}));
    lanes.push_back(makeLane(2, {{20, 60}, {20, 0}}, {3}));
    map = LaneMap(std::move(lanes));
    route = Route::build(map, {1, 3});
    ego.position_m = Position2d(0, 0);
    opt.enabled = true;
  }
  /// Everything VISIBLE but a box x in [15, 25], y in [y0, 65] around the side lane.
  VisibilityGrid raster(double y0) const {
    VisibilityGrid v = VisibilityGrid::filled(g, CellState::kVisible);
    fillBox(v, Box{15, y0, 25, 65}, CellState::kOccluded);
    return v;
  }
  OcclusionMemoryUpdate step(const OcclusionMemory& prev, const VisibilityGrid& v, double t,
                             bool degenerate = false) const {
    return updateOcclusionMemory(prev, map, route, v, v, ego, t, degenerate, risk, opt);
  }
};

TEST(OcclusionMemory, ReoccludedStretchGrowsBackAtVmaxDtFromItsUpstreamEnd) {
  SideLane s;
  // Frame 0 sees the lane empty from y = 40 down (lane s >= 20); from frame 1 on a truck hides
  // it again from y = 10 up (lane s <= 50). A hidden phantom can only have come in from the
  // upstream end, s = 20, at up to v_max = 12.5 m/s: 1.25 m per 0.1 s frame.
  OcclusionMemoryUpdate u = s.step(OcclusionMemory{}, s.raster(40.0), 0.0);
  EXPECT_EQ(u.reset, MemoryReset::kFirstFrame);
  const TrackedLane* a = findTrackedLane(u.memory, 2);
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->possible.size(), 1U);
  EXPECT_NEAR(a->possible[0].lo_m, 0.0, 1e-9);
  EXPECT_NEAR(a->possible[0].hi_m, 20.0, 1e-9);
  const VisibilityGrid later = s.raster(10.0);
  // Memoryless, the PVS ends where the truck's shadow ends: s_e = 50.
  const RiskResult plain = assessRisk(s.map, s.route, later, s.ego, s.risk);
  ASSERT_EQ(plain.dynamic_pvs.size(), 1U);
  EXPECT_NEAR(plain.dynamic_pvs[0].s_end_m, 50.0, 0.05);
  for (int k = 1; k <= 23; ++k) {
    u = s.step(u.memory, later, 0.1 * k);
    ASSERT_EQ(u.reset, MemoryReset::kNone) << k;
    a = findTrackedLane(u.memory, 2);
    ASSERT_NE(a, nullptr);
    ASSERT_EQ(a->possible.size(), 1U) << k;
    const double front = 20.0 + 1.25 * k;
    EXPECT_NEAR(a->possible[0].lo_m, 0.0, 1e-9);
    EXPECT_NEAR(a->possible[0].hi_m, front, 1e-9) << "frame " << k;
    // The PVS the risk stage finds ends in the cell holding the front (a cell the front touches
    // counts as reachable), refined by bisection to a tenth of a cell.
    const RiskResult r =
        assessRisk(s.map, s.route, u.vehicle, s.ego, s.risk, RiskMethod::kSrq, &u.pedestrian);
    if (front >= 50.0 - 37.5 + 1.75 + 0.5) {  // node within v_max T_pred of the conflict
      ASSERT_EQ(r.dynamic_pvs.size(), 1U) << k;
      EXPECT_GE(r.dynamic_pvs[0].s_end_m, front - 0.03) << k;
      EXPECT_LE(r.dynamic_pvs[0].s_end_m, front + 0.2 + 0.03) << k;
      EXPECT_DOUBLE_EQ(r.dynamic_pvs[0].v_max_mps, s.risk.vehicle_v_max_mps);
    }
  }
  // Frame 24: the front (50) has reached the end of the shadow: the memoryless PVS again.
  u = s.step(u.memory, later, 2.4);
  const RiskResult r24 =
      assessRisk(s.map, s.route, u.vehicle, s.ego, s.risk, RiskMethod::kSrq, &u.pedestrian);
  ASSERT_EQ(r24.dynamic_pvs.size(), 1U);
  EXPECT_NEAR(r24.dynamic_pvs[0].s_end_m, plain.dynamic_pvs[0].s_end_m, 1e-9);
  EXPECT_NEAR(r24.dynamic_pvs[0].s_start_m, plain.dynamic_pvs[0].s_start_m, 1e-9);
}

TEST(OcclusionMemory, AnUnchangingSceneClearsNothing) {
  SideLane s;
  const VisibilityGrid v = s.raster(10.0);
  OcclusionMemoryUpdate u = s.step(OcclusionMemory{}, v, 0.0);
  for (int k = 1; k <= 10; ++k) {
    u = s.step(u.memory, v, 0.1 * k);
    EXPECT_EQ(u.reset, MemoryReset::kNone);
    EXPECT_EQ(u.vehicle_cells_cleared, 0U);
    EXPECT_EQ(u.pedestrian_cells_cleared, 0U);
    EXPECT_EQ(u.vehicle.cells, v.cells);
    EXPECT_EQ(u.pedestrian.cells, v.cells);
  }
}

// Each reset rule: the frame after two carried frames breaks one rule; the rasters returned are
// the inputs bit for bit, so the risk result is the memoryless one, and the state restarts.
class ResetRule : public ::testing::TestWithParam<MemoryReset> {};

TEST_P(ResetRule, RestoresTheMemorylessResultBitForBit) {
  SideLane s;
  OcclusionMemoryUpdate u = s.step(OcclusionMemory{}, s.raster(40.0), 0.0);
  const VisibilityGrid later = s.raster(10.0);
  u = s.step(u.memory, later, 0.1);
  u = s.step(u.memory, later, 0.2);
  ASSERT_GT(u.vehicle_cells_cleared, 0U);  // the memory is doing something
  const OcclusionMemory carried = u.memory;

  double t = 0.3;
  bool degenerate = false;
  EgoState ego = s.ego;
  LaneMap map = s.map;
  Route route = s.route;
  VisibilityGrid v = later;
  OcclusionMemory prev = carried;
  switch (GetParam()) {
    case MemoryReset::kFirstFrame:
      prev = OcclusionMemory{};
      break;
    case MemoryReset::kStampNotIncreasing:
      t = 0.2;  // equal stamp
      break;
    case MemoryReset::kStampGap:
      t = 0.2 + s.opt.max_gap_s + 0.01;
      break;
    case MemoryReset::kPoseJump:
      ego.position_m.x() += s.opt.max_ego_speed_mps * 0.1 + s.opt.pose_jump_tolerance_m + 0.1;
      break;
    case MemoryReset::kMapChanged: {
      std::vector<Lane> lanes = s.map.lanes();
      lanes.push_back(makeLane(9, {{-10, 5}, {-5, 5}}));
      map = LaneMap(std::move(lanes));
      route = Route::build(map, {1, 3});
      break;
    }
    case MemoryReset::kRouteChanged:
      route = Route::build(map, {2, 3});
      break;
    case MemoryReset::kDegenerateScan:
      degenerate = true;
      break;
    case MemoryReset::kGridChanged: {
      GridGeometry g = s.g;
      g.origin_m.x() += 0.1;  // half a cell: another lattice
      v = VisibilityGrid::filled(g, CellState::kVisible);
      fillBox(v, Box{15, 10, 25, 65}, CellState::kOccluded);
      break;
    }
    case MemoryReset::kNone:
    case MemoryReset::kMisregistered:  // set by FramePipeline, not by the update (its own test)
      FAIL();
  }
  const OcclusionMemoryUpdate r =
      updateOcclusionMemory(prev, map, route, v, v, ego, t, degenerate, s.risk, s.opt);
  EXPECT_EQ(r.reset, GetParam());
  EXPECT_EQ(r.vehicle.cells, v.cells);
  EXPECT_EQ(r.pedestrian.cells, v.cells);
  EXPECT_EQ(r.vehicle_cells_cleared, 0U);
  EXPECT_EQ(r.pedestrian_cells_cleared, 0U);
  EXPECT_EQ(r.memory.frames, 0U);
  const RiskResult plain = assessRisk(map, route, v, ego, s.risk);
  const RiskResult mem =
      assessRisk(map, route, r.vehicle, ego, s.risk, RiskMethod::kSrq, &r.pedestrian);
  EXPECT_EQ(mem.route_profile.vehicle_risk, plain.route_profile.vehicle_risk);
  EXPECT_EQ(mem.route_profile.pedestrian_risk, plain.route_profile.pedestrian_risk);
  ASSERT_EQ(mem.dynamic_pvs.size(), plain.dynamic_pvs.size());
  for (std::size_t i = 0; i < mem.dynamic_pvs.size(); ++i) {
    EXPECT_EQ(mem.dynamic_pvs[i].s_start_m, plain.dynamic_pvs[i].s_start_m);
    EXPECT_EQ(mem.dynamic_pvs[i].s_end_m, plain.dynamic_pvs[i].s_end_m);
  }
  // The state restarted from this frame: everything unseen now is possible.
  if (const TrackedLane* a = findTrackedLane(r.memory, 2)) {
    EXPECT_TRUE(isPossible(*a, 45.0));
  }
}

INSTANTIATE_TEST_SUITE_P(AllRules, ResetRule,
                         ::testing::Values(MemoryReset::kFirstFrame,
                                           MemoryReset::kStampNotIncreasing, MemoryReset::kStampGap,
                                           MemoryReset::kPoseJump, MemoryReset::kMapChanged,
                                           MemoryReset::kRouteChanged, MemoryReset::kDegenerateScan,
                                           MemoryReset::kGridChanged),
                         [](const ::testing::TestParamInfo<MemoryReset>& i) {
                           std::string n(toString(i.param));
                           n.erase(std::remove(n.begin(), n.end(), '-'), n.end());
                           return n;
                         });

TEST(OcclusionMemory, DecreasingAndNonFiniteStampsReset) {
  SideLane s;
  const VisibilityGrid v = s.raster(10.0);
  OcclusionMemoryUpdate u = s.step(OcclusionMemory{}, v, 1.0);
  EXPECT_EQ(s.step(u.memory, v, 0.9).reset, MemoryReset::kStampNotIncreasing);
  EXPECT_EQ(s.step(u.memory, v, std::nan("")).reset, MemoryReset::kStampNotIncreasing);
  EXPECT_EQ(s.step(u.memory, v, 1.05).reset, MemoryReset::kNone);
}

TEST(OcclusionMemory, BadInputsThrowNamingThem) {
  SideLane s;
  VisibilityGrid v = s.raster(10.0);
  s.opt.max_gap_s = 0.0;
  try {
    s.step(OcclusionMemory{}, v, 0.0);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_gap_s"), std::string::npos);
  }
  s.opt.max_gap_s = 0.5;
  v.cells.pop_back();
  EXPECT_THROW(s.step(OcclusionMemory{}, v, 0.0), InvalidArgument);
}

// ----- Property test ------------------------------------------------------------------------

// A street grid: horizontal lanes at y = 10, 20, 30 (driving +x) and vertical lanes at x = 10,
// 30 (driving -y), a little off the cell edges, each cut in two at the window's middle and reaching
// beyond it; the route is the y = 20 lanes.
LaneMap streetGrid() {
  std::vector<Lane> lanes;
  LaneId id = 1;
  for (double y : {10.13, 20.13, 30.13}) {
    lanes.push_back(makeLane(id, {{-30, y}, {20.29, y}}, {id + 1}));
    lanes.push_back(makeLane(id + 1, {{20.29, y}, {70, y}}));
    id += 2;
  }
  for (double x : {10.37, 30.37}) {
    lanes.push_back(makeLane(id, {{x, 70}, {x, 20.71}}, {id + 1}));
    lanes.push_back(makeLane(id + 1, {{x, 20.71}, {x, -30}}));
    id += 2;
  }
  return LaneMap(std::move(lanes));
}

struct VehicleAgent {
  LaneId lane;
  double s_m;
};

struct Occluder {
  Box box;
  Vector2d vel;
};

TEST(OcclusionMemoryProperty, HiddenAgentsAlwaysStayInsideTheTrackedSet) {
  const LaneMap map = streetGrid();
  const Route route = Route::build(map, {3, 4});
  RiskOptions risk;
  OcclusionMemoryOptions opt;
  opt.enabled = true;
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
#ifdef SRQ_SANITIZED
  constexpr int kSequences = 100;  // the same property; the sanitizer build checks memory safety
#else
  constexpr int kSequences = 2000;
#endif
  constexpr int kFrames = 16;
  std::size_t checked_vehicles = 0;
  std::size_t checked_pedestrians = 0;
  std::size_t cleared_total = 0;
  for (int seq = 0; seq < kSequences; ++seq) {
    EgoState ego;
    ego.position_m = Position2d(5.0 + 10.0 * u01(rng), 20.13);
    ego.speed_mps = 5.0 * u01(rng);
    std::vector<Occluder> occ;
    const int n_occ = 2 + static_cast<int>(u01(rng) * 5);
    for (int i = 0; i < n_occ; ++i) {
      const double x = -5.0 + 45.0 * u01(rng);
      const double y = 0.0 + 40.0 * u01(rng);
      occ.push_back({Box{x, y, x + 2.0 + 10.0 * u01(rng), y + 2.0 + 10.0 * u01(rng)},
                     Vector2d(-3.0 + 6.0 * u01(rng), -3.0 + 6.0 * u01(rng))});
    }
    auto rasters = [&](const EgoState& e, VisibilityGrid& veh, VisibilityGrid& ped) {
      GridGeometry g = GridGeometry::centeredOn(e.position_m, 30.0, 30.0, 0.5);
      g.origin_m.x() = std::round(g.origin_m.x() / 0.5) * 0.5;
      g.origin_m.y() = std::round(g.origin_m.y() / 0.5) * 0.5;
      ped = VisibilityGrid::filled(g, CellState::kVisible);
      for (const Occluder& o : occ) {
        fillBox(ped, o.box, CellState::kOccluded);
        const Box core{o.box.x0 + 0.6, o.box.y0 + 0.6, o.box.x0 + 1.4, o.box.y0 + 1.4};
        fillBox(ped, core, CellState::kOccupied);
      }
      for (CellState& c : ped.cells) {
        if (c == CellState::kVisible && u01(rng) < 0.03) {
          c = CellState::kOccluded;  // no return there
        }
      }
      veh = ped;
      for (CellState& c : veh.cells) {
        if (c == CellState::kOccluded && u01(rng) < 0.1) {
          c = CellState::kVisible;  // the taller target is seen more often
        }
      }
    };
    VisibilityGrid veh;
    VisibilityGrid ped;
    rasters(ego, veh, ped);
    auto hidden = [](const VisibilityGrid& v, const Position2d& p) {
      return v.stateAt(p) != CellState::kVisible;  // outside the raster: never seen
    };
    std::vector<VehicleAgent> cars;
    for (int i = 0; i < 40; ++i) {
      const Lane& l =
          map.lanes()[static_cast<std::size_t>(u01(rng) * static_cast<double>(map.size()))];
      const VehicleAgent a{l.id, u01(rng) * l.centerline.length_m()};
      if (hidden(veh, l.centerline.pointAt(a.s_m))) {
        cars.push_back(a);
      }
    }
    std::vector<Position2d> people;
    for (int i = 0; i < 40; ++i) {
      const Position2d p = ego.position_m + Position2d(-16 + 32 * u01(rng), -16 + 32 * u01(rng));
      if (hidden(ped, p)) {
        people.push_back(p);
      }
    }
    double t = 100.0 * u01(rng);
    OcclusionMemoryUpdate up =
        updateOcclusionMemory(OcclusionMemory{}, map, route, veh, ped, ego, t, false, risk, opt);
    for (int f = 1; f < kFrames; ++f) {
      const double dt = u01(rng) < 0.05 ? 0.7 : 0.05 + 0.15 * u01(rng);  // 5 %: a gap (reset)
      t += dt;
      EgoState next = ego;
      next.position_m.x() += ego.speed_mps * dt;
      for (Occluder& o : occ) {
        o.box.x0 += o.vel.x() * dt;
        o.box.x1 += o.vel.x() * dt;
        o.box.y0 += o.vel.y() * dt;
        o.box.y1 += o.vel.y() * dt;
      }
      rasters(next, veh, ped);
      // Cars drive up to v_max dt forward (at times exactly that), pedestrians walk up to v_ped dt
      // anywhere; each ends hidden or, if it cannot, is seen and stops being a phantom.
      std::vector<VehicleAgent> cars_next;
      for (const VehicleAgent& a : cars) {
        for (int attempt = 0; attempt < 12; ++attempt) {
          const double frac = attempt == 0 ? 1.0 : u01(rng);
          VehicleAgent b = a;
          b.s_m += frac * risk.vehicle_v_max_mps * dt;
          bool gone = false;
          while (b.s_m > map.at(b.lane).centerline.length_m()) {
            const Lane& l = map.at(b.lane);
            if (l.successors.empty()) {
              gone = true;
              break;
            }
            b.s_m -= l.centerline.length_m();
            b.lane = l.successors.front();
          }
          if (gone) {
            break;
          }
          if (hidden(veh, map.at(b.lane).centerline.pointAt(b.s_m))) {
            cars_next.push_back(b);
            break;
          }
        }
      }
      cars = std::move(cars_next);
      std::vector<Position2d> people_next;
      for (const Position2d& p : people) {
        for (int attempt = 0; attempt < 12; ++attempt) {
          const double ang = 6.283185307179586 * u01(rng);
          const double r = (attempt == 0 ? 1.0 : u01(rng)) * risk.pedestrian_v_max_mps * dt;
          const Position2d q = p + r * Vector2d(std::cos(ang), std::sin(ang));
          if (hidden(ped, q)) {
            people_next.push_back(q);
            break;
          }
        }
      }
      people = std::move(people_next);

      const OcclusionMemory prev = up.memory;
      up = updateOcclusionMemory(prev, map, route, veh, ped, next, t, false, risk, opt);
      ego = next;
      cleared_total += up.vehicle_cells_cleared + up.pedestrian_cells_cleared;

      // 1. Every hidden agent lies inside the tracked set and in a cell the risk stage sees as
      //    not VISIBLE.
      for (const VehicleAgent& a : cars) {
        if (const TrackedLane* tl = findTrackedLane(up.memory, a.lane)) {
          ASSERT_TRUE(isPossible(*tl, a.s_m))
              << "seq " << seq << " frame " << f << " lane " << a.lane << " s " << a.s_m;
        }
        ASSERT_NE(up.vehicle.stateAt(map.at(a.lane).centerline.pointAt(a.s_m)), CellState::kVisible)
            << "seq " << seq << " frame " << f;
        ++checked_vehicles;
      }
      for (const Position2d& p : people) {
        ASSERT_NE(up.pedestrian.stateAt(p), CellState::kVisible)
            << "seq " << seq << " frame " << f << " at " << p.transpose();
        ++checked_pedestrians;
      }
      // 2. The rasters change only where the memory proved absence: OCCLUDED -> VISIBLE.
      for (std::size_t i = 0; i < veh.cells.size(); ++i) {
        if (up.vehicle.cells[i] != veh.cells[i]) {
          ASSERT_EQ(veh.cells[i], CellState::kOccluded);
          ASSERT_EQ(up.vehicle.cells[i], CellState::kVisible);
        }
        if (up.pedestrian.cells[i] != ped.cells[i]) {
          ASSERT_EQ(ped.cells[i], CellState::kOccluded);
          ASSERT_EQ(up.pedestrian.cells[i], CellState::kVisible);
        }
      }
      // 3. The tracked set shrinks only where this scan saw VISIBLE: a lane point possible before
      //    and not now lies in a VISIBLE cell of this frame's vehicle raster.
      if (up.reset == MemoryReset::kNone) {
        for (const TrackedLane& tl : prev.lanes) {
          const TrackedLane* now = findTrackedLane(up.memory, tl.id);
          if (now == nullptr) {
            continue;
          }
          for (const LaneInterval& iv : tl.possible) {
            for (int k = 1; k <= 3; ++k) {  // inside: an end may sit on a cell edge
              const double sm = iv.lo_m + (iv.hi_m - iv.lo_m) * k / 4.0;
              // (points within 1e-6 m of a possible interval count as possible: the cuts fall on
              // cell edges, where lane s carries rounding noise)
              if (!isPossible(*now, sm) && !isPossible(*now, sm - 1e-6) &&
                  !isPossible(*now, sm + 1e-6)) {
                ASSERT_EQ(veh.stateAt(map.at(tl.id).centerline.pointAt(sm)), CellState::kVisible)
                    << "seq " << seq << " frame " << f << " lane " << tl.id << " s " << sm << " iv "
                    << iv.lo_m << " " << iv.hi_m << " now " << [&] {
                         std::string o;
                         for (const auto& x : now->possible) {
                           o += std::to_string(x.lo_m) + "-" + std::to_string(x.hi_m) + " ";
                         }
                         return o;
                       }();
              }
            }
          }
        }
      }
    }
  }
  // The test exercised something: many agents checked, many cells cleared.
  // (Thresholds per 2000 sequences, scaled to the number run.)
  constexpr std::size_t kScale = kSequences;
  EXPECT_GT(checked_vehicles, 25U * kScale);
  EXPECT_GT(checked_pedestrians, 25U * kScale);
  EXPECT_GT(cleared_total, 50U * kScale);
}

}  // namespace
}  // namespace srq::risk

// Baseline 2 as a particle filter across frames (Yu et al. 2019): the reset falls back to the
// memoryless draw bit for bit, no particle survives in light, a stretch seen empty refills only
// from upstream at v_max, a stationary scene keeps SRQ's g, and every reset rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "risk/test_utils.hpp"
#include "srq/risk/particles.hpp"
#include "srq/risk/srq.hpp"

namespace srq::risk {
namespace {

void expectSameResult(const RiskResult& a, const RiskResult& b) {
  ASSERT_EQ(a.dynamic_pvs.size(), b.dynamic_pvs.size());
  for (std::size_t i = 0; i < a.dynamic_pvs.size(); ++i) {
    const DynamicPvs& p = a.dynamic_pvs[i];
    const DynamicPvs& q = b.dynamic_pvs[i];
    EXPECT_EQ(p.lane_id, q.lane_id);
    EXPECT_EQ(p.s_start_m, q.s_start_m);
    EXPECT_EQ(p.s_end_m, q.s_end_m);
    EXPECT_EQ(p.particle_count, q.particle_count);
    EXPECT_EQ(p.particle_g, q.particle_g);  // bit for bit
    EXPECT_EQ(p.conflict_route_s_m, q.conflict_route_s_m);
  }
  EXPECT_EQ(a.route_profile.s_m, b.route_profile.s_m);
  EXPECT_EQ(a.route_profile.vehicle_risk, b.route_profile.vehicle_risk);
  EXPECT_EQ(a.route_profile.risk, b.route_profile.risk);
}

ParticleFilterUpdate step(const ParticleFilterState& prev, const test::Scene& sc, double t_s) {
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  return updateParticleFilter(prev, scene, t_s);
}

RiskResult memoryless(const test::Scene& sc) {
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  return assessParticles(scene);
}

TEST(ParticleFilter, FirstFrameEqualsTheMemorylessDraw) {
  for (test::Scene sc : {test::singlePvsScene(), test::tJunctionScene()}) {
    sc.options.pedestrians_enabled = false;
    const ParticleFilterUpdate u = step(ParticleFilterState{}, sc, 0.0);
    EXPECT_EQ(u.reset, MemoryReset::kFirstFrame);
    ASSERT_FALSE(u.result.dynamic_pvs.empty());
    expectSameResult(u.result, memoryless(sc));
    // The draw is kept as the belief: every particle of every stretch but those that fell into
    // a VISIBLE cell at a stretch end (refined to a tenth of a cell).
    int drawn = 0;
    for (const DynamicPvs& p : u.result.dynamic_pvs) {
      drawn += p.particle_count;
    }
    EXPECT_EQ(u.state.particles.size() + u.removed_visible, static_cast<std::size_t>(drawn));
    EXPECT_LT(u.removed_visible, static_cast<std::size_t>(drawn) / 50);
    EXPECT_TRUE(u.state.valid);
    EXPECT_EQ(u.state.frames, 0U);
  }
}

TEST(ParticleFilter, CarriedFrameDiffersAndResetsFallBack) {
  test::Scene sc = test::singlePvsScene();
  const ParticleFilterUpdate u0 = step(ParticleFilterState{}, sc, 1.0);
  const ParticleFilterUpdate u1 = step(u0.state, sc, 1.1);
  EXPECT_EQ(u1.reset, MemoryReset::kNone);
  EXPECT_EQ(u1.state.frames, 1U);
  ASSERT_EQ(u1.result.dynamic_pvs.size(), 1U);
  EXPECT_NE(u1.result.dynamic_pvs[0].particle_g, u0.result.dynamic_pvs[0].particle_g);
  const RiskResult fresh = memoryless(sc);

  // (e) a stamp that does not increase (equal, earlier, not finite) restarts from this frame.
  for (double t : {1.1, 1.05, std::numeric_limits<double>::quiet_NaN()}) {
    const ParticleFilterUpdate r = step(u1.state, sc, t);
    EXPECT_EQ(r.reset, MemoryReset::kStampNotIncreasing) << t;
    EXPECT_EQ(r.state.frames, 0U);
    expectSameResult(r.result, fresh);
  }
  // A gap above memory.max_gap_s (0.5 s).
  const ParticleFilterUpdate gap = step(u1.state, sc, 1.1 + 0.51);
  EXPECT_EQ(gap.reset, MemoryReset::kStampGap);
  expectSameResult(gap.result, fresh);
  // A pose jump (10 m in 0.1 s > 30 m/s * 0.1 s + 1 m).
  test::Scene jumped = sc;
  jumped.ego.position_m = Position2d(-10.0, 0.0);
  const ParticleFilterUpdate pj = step(u1.state, jumped, 1.2);
  EXPECT_EQ(pj.reset, MemoryReset::kPoseJump);
  expectSameResult(pj.result, memoryless(jumped));
  // Another route on the same map.
  test::Scene rerouted = sc;
  rerouted.route = Route::build(rerouted.map, {1});
  const ParticleFilterUpdate rr = step(u1.state, rerouted, 1.2);
  EXPECT_EQ(rr.reset, MemoryReset::kRouteChanged);
  expectSameResult(rr.result, memoryless(rerouted));
  // Another map (lane 2 moved by a metre).
  std::vector<Lane> lanes = sc.map.lanes();
  for (Lane& l : lanes) {
    if (l.id == 2) {
      l.centerline = Polyline({{21, 20}, {20, 0}});
    }
  }
  test::Scene remapped = sc;
  remapped.map = LaneMap(std::move(lanes));
  remapped.route = Route::build(remapped.map, {1, 3});
  const ParticleFilterUpdate mc = step(u1.state, remapped, 1.2);
  EXPECT_EQ(mc.reset, MemoryReset::kMapChanged);
  expectSameResult(mc.result, memoryless(remapped));
}

// (b) The ego drives through the T-junction; the raster is re-cast from its position every
// frame. After every update no particle lies in a VISIBLE cell, every particle is on a lane of
// the window, and the set never exceeds particle_count.
TEST(ParticleFilter, NoParticleSurvivesInAVisibleCell) {
  test::Scene sc = test::tJunctionScene(5.0);
  sc.options.pedestrians_enabled = false;
  sc.options.particle_count = 8000;
  ParticleFilterState state;
  std::size_t removed = 0;
  for (int k = 0; k < 40; ++k) {
    const double x = 0.5 * k;  // 5 m/s at 10 Hz
    sc.ego = test::egoAt(x, 0.0, 5.0);
    sc.grid = test::rayCastGrid(test::gridOver(-15, -15, 65, 55), Position2d(x, 0.0),
                                {{5, 3, 17, 30}}, 40.0);
    const ParticleFilterUpdate u = step(state, sc, 0.1 * k);
    EXPECT_EQ(u.reset, k == 0 ? MemoryReset::kFirstFrame : MemoryReset::kNone);
    EXPECT_LE(u.state.particles.size(), 8000U);
    for (const Particle& p : u.state.particles) {
      const Position2d at = sc.map.at(p.lane_id).centerline.pointAt(p.s_m);
      ASSERT_NE(sc.grid.stateAt(at), CellState::kVisible)
          << "frame " << k << " lane " << p.lane_id << " s " << p.s_m;
      ASSERT_GE(p.v_mps, 0.0);
      ASSERT_LE(p.v_mps, sc.options.vehicle_v_max_mps);
    }
    removed += u.removed_visible;
    state = u.state;
  }
  // The ego's approach uncovers more of lane 2 than it hides: particles were taken away.
  EXPECT_GT(removed, 0U);
  EXPECT_FALSE(state.particles.empty());
}

// (c) Lane 2 runs straight along y = 10 from x = 0 to 100 (no predecessor: traffic enters at
// x = 0), all of it occluded at first. Frames 1-3 see x in [40, 60] empty; from frame 4 it is
// occluded again. A hidden vehicle inside [40, 60] after frame 3 must have entered across x = 40
// since then, so the front of the particles there lies at most v_max (t - t_3) beyond 40; the
// rest of the lane keeps its particles.
TEST(ParticleFilter, ASeenStretchRefillsOnlyFromUpstream) {
  std::vector<Lane> lanes;
  lanes.push_back(test::makeLane(1, {{0, -10}, {100, -10}}));
  lanes.push_back(test::makeLane(2, {{0, 10}, {100, 10}}));
  test::Scene sc{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), test::egoAt(50, -10, 0.0),
                 RiskOptions()};
  sc.route = Route::build(sc.map, {1});
  sc.options.pedestrians_enabled = false;
  sc.options.particle_count = 20000;
  const GridGeometry g = test::gridOver(-5, -15, 105, 15, 0.5);
  VisibilityGrid hidden = VisibilityGrid::filled(g, CellState::kOccluded);
  test::fillBox(hidden, {-5, -15, 105, -5}, CellState::kVisible);  // the route lane's side
  VisibilityGrid seen = hidden;
  test::fillBox(seen, {40, 5, 60, 15}, CellState::kVisible);

  const double dt = 0.1;
  const double v_max = sc.options.vehicle_v_max_mps;
  ParticleFilterState state;
  double t_last_seen = 0.0;
  for (int k = 0; k <= 12; ++k) {
    const bool lit = k >= 1 && k <= 3;
    sc.grid = lit ? seen : hidden;
    const double t = dt * k;
    const ParticleFilterUpdate u = step(state, sc, t);
    ASSERT_EQ(u.reset, k == 0 ? MemoryReset::kFirstFrame : MemoryReset::kNone);
    if (lit) {
      t_last_seen = t;
    }
    double front = -1.0;  // largest s of a particle in [40, 60)
    std::size_t beyond = 0;
    for (const Particle& p : u.state.particles) {
      if (p.lane_id != 2) {
        continue;
      }
      if (p.s_m >= 40.0 && p.s_m < 60.0) {  // the lit cells: x in [40, 60)
        front = std::max(front, p.s_m);
      }
      beyond += p.s_m > 60.0 ? 1 : 0;
    }
    if (lit) {
      EXPECT_LT(front, 0.0) << "frame " << k << ": a particle survived in light";
    } else if (k > 3) {
      // Cells are 0.5 m: the lit stretch's first cell starts at x = 40 exactly.
      const double bound = 40.0 + v_max * (t - t_last_seen) + 1e-9;
      EXPECT_LE(front, bound) << "frame " << k;
      // Fast particles (up to v_max) did enter: the front is past 80 % of the bound's advance.
      EXPECT_GE(front, 40.0 + 0.8 * v_max * (t - t_last_seen)) << "frame " << k;
    }
    EXPECT_GT(beyond, 0U) << "frame " << k;  // the stretch beyond 60 kept its belief
    state = u.state;
  }
}

// (d) A stationary scene repeated for 4 s (longer than T_pred = 3 s, so every particle of the
// first draw that moves faster than 4 m/s has left the stretch and been replaced by inflow at
// the lane's start): g_hat stays within Monte Carlo tolerance of SRQ's g on the whole stretch.
TEST(ParticleFilter, StationarySceneKeepsSrqG) {
  test::Scene sc = test::singlePvsScene();
  ParticleFilterState state;
  for (int k = 0; k <= 40; ++k) {
    const ParticleFilterUpdate u = step(state, sc, 0.1 * k);
    ASSERT_EQ(u.reset, k == 0 ? MemoryReset::kFirstFrame : MemoryReset::kNone);
    state = u.state;
    if (k % 10 != 0) {
      continue;
    }
    ASSERT_EQ(u.result.dynamic_pvs.size(), 1U);
    const DynamicPvs& p = u.result.dynamic_pvs[0];
    EXPECT_NEAR(p.s_start_m, 0.0, 1e-9);
    EXPECT_NEAR(p.s_end_m, 16.5, 0.05);
    const double g_peak = srqG(p.s_end_m, p.s_start_m, p.s_end_m, 12.5, 3.0);
    double worst = 0.0;
    for (std::size_t i = 0; i < p.particle_g.size(); ++i) {
      const double s = p.s_start_m + (static_cast<double>(i) + 0.5) * p.particle_bin_m;
      worst =
          std::max(worst, std::abs(p.particle_g[i] - srqG(s, p.s_start_m, p.s_end_m, 12.5, 3.0)));
    }
    // The memoryless draw's tolerance (baselines_test.cpp: 4e4 particles, 3 % of the peak); the
    // filter measures about 1 % here, frame after frame.
    EXPECT_LE(worst, 0.03 * g_peak) << "frame " << k;
  }
}

}  // namespace
}  // namespace srq::risk

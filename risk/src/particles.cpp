#include "srq/risk/particles.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "reset_rules_impl.hpp"
#include "srq/risk/risk_map.hpp"
#include "zones_impl.hpp"

namespace srq::risk {
namespace {

using Rng = std::mt19937_64;
using Unit = std::uniform_real_distribution<double>;

// Lane ends a particle may pass in one step (prediction or frame-to-frame motion).
constexpr int kMaxDepth = 32;

// A random successor index of `lane` (one draw).
std::size_t pickSuccessor(const Lane& lane, Rng& rng, Unit& unit) {
  return std::min<std::size_t>(
      lane.successors.size() - 1,
      static_cast<std::size_t>(unit(rng) * static_cast<double>(lane.successors.size())));
}

// The bins of one occluded stretch and the particles that pass them over T_pred.
class StretchBins {
 public:
  StretchBins(const detail::OccludedStretch& st, double reach_m, double bin_m)
      : s0_(st.s0_m), bin_(bin_m) {
    const double len = st.s1_m - st.s0_m;
    n_bins_ = static_cast<std::size_t>(std::ceil((len + reach_m) / bin_m)) + 1;
    counts_.assign(n_bins_, 0);
    weights_.assign(n_bins_, 0.0);
  }

  // Propagates a particle at lane s `x` of `lane0` with speed v along the lane graph for t_pred
  // at constant speed, choosing a random successor at each lane end; the particle passes every
  // position in [x, x + v T] of its path (PVS s = lane s of lane0).
  void pass(const LaneMap& map, const Lane& lane0, double x, double v, double weight,
            double t_pred_s, Rng& rng, Unit& unit) {
    double end = x + v * t_pred_s;
    double lane_end = lane0.centerline.length_m();
    const Lane* lane = &lane0;
    double pvs_at_lane0 = 0.0;
    int depth = 0;
    while (end > pvs_at_lane0 + lane_end && depth < kMaxDepth) {
      if (lane->successors.empty()) {
        end = pvs_at_lane0 + lane_end;  // the map ends: the particle stops there
        break;
      }
      const std::size_t k = pickSuccessor(*lane, rng, unit);
      pvs_at_lane0 += lane_end;
      lane = &map.at(lane->successors[k]);
      lane_end = lane->centerline.length_m();
      ++depth;
    }
    // Bins whose centre the particle passes.
    const double b0 = std::ceil((x - s0_) / bin_ - 0.5);
    const double b1 = std::floor((end - s0_) / bin_ - 0.5);
    for (auto b = static_cast<long>(std::max(0.0, b0));
         b <= static_cast<long>(b1) && b < static_cast<long>(n_bins_); ++b) {
      ++counts_[static_cast<std::size_t>(b)];
      weights_[static_cast<std::size_t>(b)] += weight;
    }
    ++n_;
    if (n_ == 1) {
      common_weight_ = weight;
    } else if (weight != common_weight_) {
      equal_weights_ = false;
    }
  }

  int count() const { return n_; }

  // g_hat(s) = measure of (x, v) reaching s: (L v_max) * share of the set's particles passing s
  // for equal weights (the fresh draw: weight = L v_max / n), the sum of the passing particles'
  // weights otherwise. The equal-weight form is the memoryless one, bit for bit.
  std::vector<float> g() const {
    std::vector<float> out(n_bins_);
    for (std::size_t b = 0; b < n_bins_; ++b) {
      out[b] = equal_weights_ ? static_cast<float>(common_weight_ * counts_[b])
                              : static_cast<float>(weights_[b]);
    }
    return out;
  }

 private:
  double s0_;
  double bin_;
  std::size_t n_bins_ = 0;
  std::vector<std::uint32_t> counts_;
  std::vector<double> weights_;
  int n_ = 0;
  double common_weight_ = 0.0;
  bool equal_weights_ = true;
};

// The stretch's dynamic PVS from its bins, if its reachable stretch meets the route corridor
// ahead of the ego (the particles that can collide with the route path).
void emitSet(RiskScene::Impl& m, const detail::OccludedStretch& st, const StretchBins& bins,
             RiskResult& r) {
  const double len = st.s1_m - st.s0_m;
  const double reach = m.vehicle_reach_m;
  const auto hit = m.firstConflict(st.lane_id, st.s0_m, len + reach);
  if (!hit) {
    return;
  }
  DynamicPvs set;
  set.model = PvsModel::kParticles;
  set.lane_id = st.lane_id;
  set.s_start_m = st.s0_m;
  set.s_end_m = st.s1_m;
  set.v_max_mps = m.options->vehicle_v_max_mps;
  set.t_pred_s = m.t_pred_s;
  set.conflict_route_s_m = hit->route_s_m;
  set.conflict_pvs_s_m = st.s0_m + hit->distance_m;
  set.conflict_position_m = hit->position_m;
  set.particle_count = bins.count();
  set.particle_bin_m = m.options->node_step_m;
  set.particle_g = bins.g();
  set.occluded_pieces.push_back({st.lane_id, st.s0_m, st.s1_m, st.s0_m});
  m.reachPieces(st.lane_id, st.s1_m, st.s1_m, reach, set.reach_pieces);
  r.dynamic_pvs.push_back(std::move(set));
}

// The memoryless assessment; `drawn`, when given, receives the particles it drew (map frame).
RiskResult assessFresh(RiskScene::Impl& m, const std::vector<detail::OccludedStretch>& stretches,
                       std::vector<Particle>* drawn) {
  const RiskOptions& opt = *m.options;
  RiskResult r = detail::newResult(m, RiskMethod::kParticles);
  const double v_max = opt.vehicle_v_max_mps;
  // Yu et al. 2019: particles over every occluded lane cell, no node classification.
  double total_len = 0.0;
  for (const auto& st : stretches) {
    total_len += st.s1_m - st.s0_m;
  }
  if (stretches.empty() || total_len <= 0.0) {
    r.route_profile = computeRouteProfile(r, *m.map, *m.route, opt);
    return r;
  }
  Rng rng(opt.particle_seed);
  Unit unit(0.0, 1.0);
  for (const detail::OccludedStretch& st : stretches) {
    const double len = st.s1_m - st.s0_m;
    const int n = std::max(1, static_cast<int>(std::lround(opt.particle_count * len / total_len)));
    const double weight = len * v_max / n;
    StretchBins bins(st, m.vehicle_reach_m, opt.node_step_m);
    const Lane& lane0 = m.map->at(st.lane_id);
    for (int p = 0; p < n; ++p) {
      const double x = st.s0_m + len * unit(rng);
      const double v = v_max * unit(rng);
      bins.pass(*m.map, lane0, x, v, weight, m.t_pred_s, rng, unit);
      if (drawn != nullptr) {
        drawn->push_back({st.lane_id, x, v, weight});
      }
    }
    emitSet(m, st, bins, r);
  }
  // Yu et al. model vehicles only (paper V-A: baseline 2 cannot handle occluded pedestrians).
  r.route_profile = computeRouteProfile(r, *m.map, *m.route, opt);
  return r;
}

// ----- Filter helpers -----

const CoveredLane* findCovered(const std::vector<CoveredLane>& covered, LaneId id) {
  const auto it = std::lower_bound(covered.begin(), covered.end(), id,
                                   [](const CoveredLane& c, LaneId i) { return c.id < i; });
  return it != covered.end() && it->id == id ? &*it : nullptr;
}

bool contains(const CoveredLane* c, double s_m) {
  if (c == nullptr) {
    return false;
  }
  return std::ranges::any_of(
      c->intervals, [s_m](const LaneInterval& iv) { return s_m >= iv.lo_m && s_m <= iv.hi_m; });
}

// The lane and the coverage of the last lane id asked for: particles come grouped by lane, so
// this saves a hash and a binary search per particle.
class LaneLookup {
 public:
  LaneLookup(const LaneMap& map, const std::vector<CoveredLane>& covered)
      : map_(map), covered_(covered) {}
  const Lane* lane(LaneId id) {
    refresh(id);
    return lane_;
  }
  const CoveredLane* covered(LaneId id) {
    refresh(id);
    return cov_;
  }

 private:
  void refresh(LaneId id) {
    if (!valid_ || id != id_) {
      id_ = id;
      lane_ = map_.find(id);
      cov_ = findCovered(covered_, id);
      valid_ = true;
    }
  }
  const LaneMap& map_;
  const std::vector<CoveredLane>& covered_;
  bool valid_ = false;
  LaneId id_ = 0;
  const Lane* lane_ = nullptr;
  const CoveredLane* cov_ = nullptr;
};

// The tracked window: every near lane's samples within the search radius of the ego (the hull
// the baselines' occluded stretches come from), as one interval of lane s per lane.
std::vector<CoveredLane> trackedWindow(RiskScene::Impl& m) {
  std::vector<CoveredLane> out;
  for (LaneId id : m.near_lanes) {  // sorted by id
    const detail::LaneSamples& ls = m.samples(id);
    if (ls.near_end <= ls.near_begin) {
      continue;
    }
    const double lo = ls.s(ls.near_begin);
    const double hi = std::min(ls.length_m(), ls.s(ls.near_end - 1));
    if (hi > lo) {
      out.push_back({id, {{lo, hi}}});
    }
  }
  return out;
}

// [lo, hi] minus the intervals of `c` (sorted, disjoint).
std::vector<LaneInterval> subtract(double lo, double hi, const CoveredLane* c) {
  std::vector<LaneInterval> out;
  double at = lo;
  if (c != nullptr) {
    for (const LaneInterval& iv : c->intervals) {
      if (iv.hi_m <= at) {
        continue;
      }
      if (iv.lo_m >= hi) {
        break;
      }
      if (iv.lo_m > at) {
        out.push_back({at, iv.lo_m});
      }
      at = std::max(at, iv.hi_m);
    }
  }
  if (hi > at) {
    out.push_back({at, hi});
  }
  return out;
}

// Stochastic rounding: floor(x) or floor(x) + 1 with the expectation x.
std::size_t drawCount(double x, Rng& rng, Unit& unit) {
  return static_cast<std::size_t>(std::floor(x + unit(rng)));
}

// Moves a particle `dist` along its lane graph (random successor at lane ends). False when it
// leaves the map (a lane without successors ends) or passes more than kMaxDepth lane ends.
bool advance(LaneLookup& lanes, Particle& p, double dist, Rng& rng, Unit& unit) {
  p.s_m += dist;
  for (int depth = 0; depth <= kMaxDepth; ++depth) {
    const Lane* lane = lanes.lane(p.lane_id);
    if (lane == nullptr) {
      return false;
    }
    const double len = lane->centerline.length_m();
    if (p.s_m <= len) {
      return true;
    }
    if (lane->successors.empty()) {
      return false;
    }
    p.s_m -= len;
    p.lane_id = lane->successors[pickSuccessor(*lane, rng, unit)];
  }
  return false;
}

// Whether the prior's flow enters `c`'s interval [lo, hi] at lo: lo is inside the lane (the
// window cuts it) or the lane's start, fed by a lane without successors' end (a map edge) or by
// a predecessor whose end is not covered (the prior holds there).
bool inflowAt(const LaneMap& map, const Lane& lane, double lo_m,
              const std::vector<CoveredLane>& covered) {
  if (lo_m > 0.0 || lane.predecessors.empty()) {
    return true;
  }
  return std::ranges::any_of(lane.predecessors, [&](LaneId pid) {
    const Lane* pred = map.find(pid);
    return pred == nullptr || !contains(findCovered(covered, pid), pred->centerline.length_m());
  });
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

// Systematic resampling to n particles of equal weight (total weight kept), in input order.
std::vector<Particle> resample(const std::vector<Particle>& in, std::size_t n, Rng& rng,
                               Unit& unit) {
  double total = 0.0;
  for (const Particle& p : in) {
    total += p.weight;
  }
  std::vector<Particle> out;
  if (!(total > 0.0) || n == 0) {
    return out;
  }
  out.reserve(n);
  const double step = total / static_cast<double>(n);
  double u = step * unit(rng);
  double cum = 0.0;
  for (const Particle& p : in) {
    cum += p.weight;
    while (u < cum && out.size() < n) {
      out.push_back({p.lane_id, p.s_m, p.v_mps, step});
      u += step;
    }
  }
  return out;
}

}  // namespace

RiskResult assessParticles(const RiskScene& scene) {
  RiskScene::Impl& m = scene.impl();
  return assessFresh(m, detail::occludedStretches(m), nullptr);
}

namespace {

// A restart from this frame alone: the memoryless draw, kept as the belief.
void restartFilter(RiskScene::Impl& m, const std::vector<detail::OccludedStretch>& stretches,
                   std::vector<CoveredLane> window, ParticleFilterUpdate& out) {
  const RiskOptions& opt = *m.options;
  ParticleFilterState& st = out.state;
  out.result = assessFresh(m, stretches, &st.particles);
  double total_len = 0.0;
  for (const auto& s : stretches) {
    total_len += s.s1_m - s.s0_m;
  }
  // New particles carry the density of this draw; a frame with little occluded lane still
  // spawns at the density of a search radius' worth, so inflow stays a few hundred particles.
  st.spawn_weight = opt.vehicle_v_max_mps * std::max(total_len, opt.search_radius_m) /
                    static_cast<double>(opt.particle_count);
  out.spawned = st.particles.size();
  // The stretch ends are refined to a tenth of a cell, so a draw can fall just inside a VISIBLE
  // cell: it counts in this frame's result (as in assessParticles) but is not kept.
  std::erase_if(st.particles, [&](const Particle& p) {
    const bool lit =
        m.stateAt(m.map->at(p.lane_id).centerline.pointAt(p.s_m)) == CellState::kVisible;
    out.removed_visible += lit ? 1 : 0;
    return lit;
  });
  st.covered = std::move(window);
}

// 1. Motion: every particle moves v dt along its lane graph. One that leaves the previous
//    coverage enters the prior's domain, which already counts it.
std::vector<Particle> moveParticles(const LaneMap& map, const ParticleFilterState& previous,
                                    double dt, Rng& rng, Unit& unit) {
  std::vector<Particle> next;
  next.reserve(previous.particles.size() + previous.particles.size() / 8);
  LaneLookup prev_lanes(map, previous.covered);
  for (Particle p : previous.particles) {
    if (advance(prev_lanes, p, p.v_mps * dt, rng, unit) &&
        contains(prev_lanes.covered(p.lane_id), p.s_m)) {
      next.push_back(p);
    }
  }
  return next;
}

// 2. Inflow: at each upstream edge of the coverage, what the uniform prior upstream sends in
//    over dt (x uniform in [lo - v_max dt, lo), v uniform; kept if it lands in [lo, hi]).
void addInflow(const LaneMap& map, const std::vector<CoveredLane>& prev_cov, double v_max,
               double dt, double w, Rng& rng, Unit& unit, std::vector<Particle>& next,
               ParticleFilterUpdate& out) {
  for (const CoveredLane& c : prev_cov) {
    const Lane* lane = map.find(c.id);
    if (lane == nullptr) {
      continue;
    }
    for (const LaneInterval& iv : c.intervals) {
      if (!inflowAt(map, *lane, iv.lo_m, prev_cov)) {
        continue;
      }
      const double span = v_max * dt;
      const std::size_t n = drawCount(span * v_max / w, rng, unit);
      for (std::size_t k = 0; k < n; ++k) {
        const double x = iv.lo_m - span * unit(rng);
        const double v = v_max * unit(rng);
        const double s = x + v * dt;
        if (s >= iv.lo_m && s <= iv.hi_m) {
          next.push_back({c.id, s, v, w});
          ++out.spawned;
        }
      }
    }
  }
}

// 3. New coverage: occluded lane never covered since the reset (or since it left the window)
//    holds the prior; seed it uniformly in (s, v) at the spawn density.
void seedNewCoverage(const std::vector<detail::OccludedStretch>& stretches,
                     const std::vector<CoveredLane>& prev_cov, double v_max, double w, Rng& rng,
                     Unit& unit, std::vector<Particle>& next, ParticleFilterUpdate& out) {
  for (const detail::OccludedStretch& s : stretches) {
    for (const LaneInterval& piece : subtract(s.s0_m, s.s1_m, findCovered(prev_cov, s.lane_id))) {
      const double len = piece.hi_m - piece.lo_m;
      const std::size_t n = drawCount(len * v_max / w, rng, unit);
      for (std::size_t k = 0; k < n; ++k) {
        const double x = piece.lo_m + len * unit(rng);
        const double v = v_max * unit(rng);
        next.push_back({s.lane_id, x, v, w});
        ++out.spawned;
      }
    }
  }
}

// 4. Measurement (Yu et al. 2019): a particle whose cell is VISIBLE would have been seen, so
//    it is dropped (weight 0); one outside this frame's window falls back to the prior.
std::vector<Particle> measure(RiskScene::Impl& m, const std::vector<CoveredLane>& window,
                              const std::vector<Particle>& next, ParticleFilterUpdate& out) {
  std::vector<Particle> kept;
  kept.reserve(next.size());
  LaneLookup new_lanes(*m.map, window);
  for (const Particle& p : next) {
    if (!contains(new_lanes.covered(p.lane_id), p.s_m)) {
      continue;
    }
    const Lane& lane = *new_lanes.lane(p.lane_id);  // in the window, so in the map
    if (m.stateAt(lane.centerline.pointAt(p.s_m)) == CellState::kVisible) {
      ++out.removed_visible;
      continue;
    }
    kept.push_back(p);
  }
  return kept;
}

// 6. Risk from the surviving particles, per occluded stretch, as assessParticles does it. The
//    stretches come in (lane id, s) order, so each particle finds its own by binary search (no
//    sort of the particles).
RiskResult estimateRisk(RiskScene::Impl& m, const std::vector<detail::OccludedStretch>& stretches,
                        const std::vector<Particle>& particles, Rng& rng, Unit& unit) {
  const LaneMap& map = *m.map;
  RiskResult r = detail::newResult(m, RiskMethod::kParticles);
  std::vector<StretchBins> bins;
  std::vector<const Lane*> lane0;
  bins.reserve(stretches.size());
  lane0.reserve(stretches.size());
  for (const detail::OccludedStretch& s : stretches) {
    bins.emplace_back(s, m.vehicle_reach_m, m.options->node_step_m);
    lane0.push_back(&map.at(s.lane_id));
  }
  for (const Particle& p : particles) {
    const auto it =
        std::lower_bound(stretches.begin(), stretches.end(), p,
                         [](const detail::OccludedStretch& s, const Particle& q) {
                           return s.lane_id != q.lane_id ? s.lane_id < q.lane_id : s.s1_m < q.s_m;
                         });
    if (it == stretches.end() || it->lane_id != p.lane_id || p.s_m < it->s0_m) {
      continue;  // not in an occluded stretch (an OCCUPIED cell, or a sliver between samples)
    }
    const auto i = static_cast<std::size_t>(it - stretches.begin());
    bins[i].pass(map, *lane0[i], p.s_m, p.v_mps, p.weight, m.t_pred_s, rng, unit);
  }
  for (std::size_t i = 0; i < stretches.size(); ++i) {
    if (bins[i].count() > 0) {
      emitSet(m, stretches[i], bins[i], r);
    }
  }
  r.route_profile = computeRouteProfile(r, map, *m.route, *m.options);
  return r;
}

}  // namespace

ParticleFilterUpdate updateParticleFilter(const ParticleFilterState& previous,
                                          const RiskScene& scene, double stamp_s) {
  RiskScene::Impl& m = scene.impl();
  const RiskOptions& opt = *m.options;
  const LaneMap& map = *m.map;
  const double v_max = opt.vehicle_v_max_mps;

  ParticleFilterUpdate out;
  const std::uint64_t key = laneMapKey(map);
  // The occlusion memory's sequence rules; a raster change does not reset: particles live on
  // lanes.
  out.reset = detail::sequenceReset(previous, key, *m.route, m.ego, stamp_s, opt.memory);
  const bool carry = out.reset == MemoryReset::kNone;
  ParticleFilterState& st = out.state;
  static_cast<FrameSequenceState&>(st) =
      detail::nextSequenceState(previous, carry, key, *m.route, m.ego, stamp_s);

  const std::vector<detail::OccludedStretch> stretches = detail::occludedStretches(m);
  std::vector<CoveredLane> window = trackedWindow(m);
  if (!carry) {
    restartFilter(m, stretches, std::move(window), out);
    return out;
  }

  const double dt = stamp_s - previous.stamp_s;
  st.spawn_weight = previous.spawn_weight;
  Rng rng(splitmix64(opt.particle_seed ^ splitmix64(st.frames)));
  Unit unit(0.0, 1.0);
  std::vector<Particle> next = moveParticles(map, previous, dt, rng, unit);
  addInflow(map, previous.covered, v_max, dt, st.spawn_weight, rng, unit, next, out);
  seedNewCoverage(stretches, previous.covered, v_max, st.spawn_weight, rng, unit, next, out);
  std::vector<Particle> kept = measure(m, window, next, out);
  // 5. Bound: above particle_count the set is resampled (systematic) to particle_count particles
  //    of equal weight, keeping the total weight.
  const auto cap = static_cast<std::size_t>(opt.particle_count);
  if (kept.size() > cap) {
    kept = resample(kept, cap, rng, unit);
    out.resampled = true;
  }
  st.particles = std::move(kept);
  st.covered = std::move(window);
  out.result = estimateRisk(m, stretches, st.particles, rng, unit);
  return out;
}

}  // namespace srq::risk

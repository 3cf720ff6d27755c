// `srq plan`: speed limits from a route risk profile and the Ceres piecewise-jerk speed plan
// (paper IV-E), as CSV files.
//
//   srq plan --route-risk route_risk.csv [--v0 V] [--a0 A] [--v-ref V] [--config F]
//            --out profile.csv [--limits-out limits.csv] [--s0 S] [--stop-s S]
//            [--plan-input plan_input.yaml | --no-plan-input]
//
// route_risk.csv: header `s_m,vehicle_risk,pedestrian_risk,risk` (as written by `srq risk`; the
// two-column `s_m,risk` is read as vehicle risk), one row per route sample.
// plan_input.yaml (srq risk writes it beside route_risk.csv; read from there by default): the
// ego's route s, speed and acceleration (defaults of --s0, --v0, --a0), the static phantom's stop
// point (default of --stop-s), the route and lane map (curvature and lane speed limits, as
// `srq process` applies them), the risk method (its `methods:` thresholds) and the base config
// (default of --config). A misregistered plan input gives the stop limit and exit status 4.
// Exit status 1 when the start is infeasible (a limit, e.g. --stop-s, cannot be met even with
// full braking) or the optimiser failed; the profile is then the braking profile.
// profile.csv: `t_s,s_m,v_mps,a_mps2,j_mps3`; limits.csv: `s_m,v_limit_mps` (combined limit).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/config.hpp"
#include "srq/services/plan_input.hpp"

namespace srq::cli {
namespace {

struct PlanArgs {
  std::string route_risk;
  std::optional<double> v0_mps;
  std::optional<double> a0_mps2;
  std::optional<double> v_ref_mps;
  std::string config;
  std::string out;
  std::string limits_out;
  std::optional<double> s0_m;
  std::optional<double> stop_s_m;
  std::string plan_input;
  bool no_plan_input = false;
};

/// The plan input to use: --plan-input, else plan_input.yaml beside the route risk file if it
/// exists (unless --no-plan-input).
std::optional<services::PlanInput> findPlanInput(const PlanArgs& a, std::string* file) {
  namespace fs = std::filesystem;
  if (a.no_plan_input) {
    return std::nullopt;
  }
  std::string path = a.plan_input;
  if (path.empty()) {
    const fs::path beside = fs::path(a.route_risk).parent_path() / "plan_input.yaml";
    std::error_code ec;
    if (!fs::exists(beside, ec)) {
      return std::nullopt;
    }
    path = beside.string();
  }
  *file = path;
  return services::readPlanInput(path);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

double parseNumber(const std::string& text, const std::string& where, const char* column) {
  const std::string t = trim(text);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (t.empty() || used != t.size()) {
    throw ParseError(where + ": " + column + " is not a number: '" + t + "'");
  }
  if (!std::isfinite(v)) {
    throw ValidationError(where + ": " + column + " is not finite");
  }
  return v;
}

/// Reads route risk rows (either header). @throws IoError / ParseError / ValidationError naming
/// file and line.
void readRouteRisk(const std::string& file, std::vector<double>& s_m, std::vector<double>& vehicle,
                   std::vector<double>& pedestrian) {
  std::ifstream in(file);
  if (!in) {
    throw IoError(file + ": cannot open route risk file");
  }
  // New files (srq risk) carry the classes apart; a two-column 's_m,risk' file (hand-made or
  // older) is read as vehicle risk.
  static const std::string kHeader = "s_m,vehicle_risk,pedestrian_risk,risk";
  static const std::string kPlain = "s_m,risk";
  std::string line;
  int line_no = 0;
  bool header = false;
  bool classes = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = file + ":" + std::to_string(line_no);
    if (trim(line).empty()) {
      continue;
    }
    if (!header) {
      std::string h = trim(line);
      if (h.size() >= 3 && static_cast<unsigned char>(h[0]) == 0xEF) {
        h = h.substr(3);  // UTF-8 BOM
      }
      if (h != kHeader && h != kPlain) {
        throw ParseError(where + ": expected header '" + kHeader + "' or '" + kPlain + "', got '" +
                         h + "'");
      }
      classes = h == kHeader;
      header = true;
      continue;
    }
    std::vector<std::string> cols;
    std::size_t pos = 0;
    while (true) {
      const auto comma = line.find(',', pos);
      cols.push_back(
          line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
      if (comma == std::string::npos) {
        break;
      }
      pos = comma + 1;
    }
    const std::size_t want = classes ? 4 : 2;
    if (cols.size() != want) {
      throw ParseError(where + ": expected " + std::to_string(want) + " columns '" +
                       (classes ? kHeader : kPlain) + "'");
    }
    const double s = parseNumber(cols[0], where, "s_m");
    const double rv = parseNumber(cols[1], where, classes ? "vehicle_risk" : "risk");
    const double rp = classes ? parseNumber(cols[2], where, "pedestrian_risk") : 0.0;
    if (classes) {
      (void)parseNumber(cols[3], where, "risk");
    }
    if (rv < 0.0 || rp < 0.0) {
      throw ValidationError(where + ": risk must be >= 0");
    }
    if (!s_m.empty() && s < s_m.back()) {
      throw ValidationError(where + ": s_m decreases (rows must be in route order)");
    }
    s_m.push_back(s);
    vehicle.push_back(rv);
    pedestrian.push_back(rp);
  }
  if (!header) {
    throw ParseError(file + ": empty file, expected header '" + kHeader + "'");
  }
}

std::FILE* openOut(const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (f == nullptr) {
    throw IoError(file + ": cannot open for writing");
  }
  return f;
}

void closeOut(std::FILE* f, const std::string& file) {
  if (std::ferror(f) != 0 || std::fclose(f) != 0) {
    throw IoError(file + ": write failed");
  }
}

/// The plan's start, stop point and reference speed: the options, else the plan input.
struct PlanStart {
  double v0 = 0.0;
  double a0 = 0.0;
  double s0 = 0.0;
  std::optional<double> stop_s;
  double v_ref = 0.0;
};

PlanStart planStart(const PlanArgs& a, const std::optional<services::PlanInput>& input,
                    const services::SrqConfig& cfg) {
  if (!a.v0_mps && !input) {
    throw InvalidArgument("--v0: required without a plan input (plan_input.yaml beside " +
                          a.route_risk + ", or --plan-input)");
  }
  PlanStart st;
  st.v0 = a.v0_mps ? *a.v0_mps : input->ego_speed_mps;
  st.a0 = a.a0_mps2 ? *a.a0_mps2 : (input ? input->ego_accel_mps2 : 0.0);
  st.s0 = a.s0_m ? *a.s0_m : (input ? input->ego_route_s_m : 0.0);
  st.stop_s = a.stop_s_m ? a.stop_s_m : input ? input->stop_route_s_m : std::nullopt;
  if (!std::isfinite(st.v0) || st.v0 < 0.0) {
    throw InvalidArgument("--v0: must be finite and >= 0");
  }
  if (!std::isfinite(st.a0) || !std::isfinite(st.s0)) {
    throw InvalidArgument("--a0 / --s0: must be finite");
  }
  st.v_ref = a.v_ref_mps.value_or(cfg.planner.v_ref_mps);
  if (!std::isfinite(st.v_ref) || st.v_ref < 0.0) {
    throw InvalidArgument("--v-ref: must be finite and >= 0");
  }
  return st;
}

/// The route of the plan input: it gives the curvature and lane speed limits.
Route routeOfPlanInput(const services::PlanInput& input, const std::string& input_file) {
  const LaneMap lanes = services::loadSceneLaneMap(input.lane_map);
  try {
    return Route::build(lanes, input.route);
  } catch (const RouteError& e) {
    throw ConfigError(input_file + ": route: " + e.what());
  }
}

void writePlanCsvFiles(const PlanArgs& a, const planning::SpeedProfile& profile,
                       const planning::SpeedLimitProfile& limits) {
  std::FILE* out = openOut(a.out);
  std::fprintf(out, "t_s,s_m,v_mps,a_mps2,j_mps3\n");
  for (std::size_t k = 0; k < profile.t_s.size(); ++k) {
    std::fprintf(out, "%.9g,%.9g,%.9g,%.9g,%.9g\n", profile.t_s[k], profile.s_m[k],
                 profile.v_mps[k], profile.a_mps2[k], profile.j_mps3[k]);
  }
  closeOut(out, a.out);
  if (!a.limits_out.empty()) {
    std::FILE* lf = openOut(a.limits_out);
    std::fprintf(lf, "s_m,v_limit_mps\n");
    for (std::size_t i = 0; i < limits.s_m.size(); ++i) {
      std::fprintf(lf, "%.9g,%.9g\n", limits.s_m[i], limits.v_limit_mps[i]);
    }
    closeOut(lf, a.limits_out);
  }
}

/// What the limits are made of: the misregistered stop, or the route risk's clusters.
void printLimitsSummary(const PlanArgs& a, const std::optional<services::PlanInput>& input,
                        bool misregistered, std::size_t risk_samples, const PlanStart& st,
                        bool have_route, const planning::SpeedLimitProfile& limits) {
  if (misregistered) {
    std::printf("misregistered scene (%s): not assessed, the limit is 0 m/s (stop)\n",
                input->reason.c_str());
  } else {
    std::printf("route risk: %zu samples from %s, %zu clusters", risk_samples, a.route_risk.c_str(),
                limits.clusters.size());
    if (st.stop_s) {
      std::printf(", stop point at s = %.2f m", *st.stop_s);
    }
    std::printf("%s\n", have_route ? ", curvature and lane limits from the route"
                                   : ", no route: road limit only");
  }
  for (const planning::RiskCluster& c : limits.clusters) {
    std::printf("  %s cluster s = [%.2f, %.2f] m, p_c = %.2f m, r_c = %.6g, ",
                planning::toString(c.risk_class), c.s_begin_m, c.s_end_m, c.weighted_s_m,
                c.total_risk);
    if (c.hasLimit()) {
      std::printf("limit %.2f m/s on [%.2f, %.2f] m\n", c.v_limit_mps, c.apply_begin_m,
                  c.apply_end_m);
    } else {
      std::printf("no limit (r_c < c_th_min)\n");
    }
  }
}

void printPlanSummary(const planning::SpeedProfile& profile) {
  const planning::PlannerSummary& sum = profile.summary;
  std::printf("plan: status %s, usable %s, %zu knots over %.2f s\n", planning::toString(sum.status),
              sum.usable ? "yes" : "no", profile.t_s.size(),
              profile.t_s.empty() ? 0.0 : profile.t_s.back());
  std::printf("  termination: %s\n", sum.termination.c_str());
  std::printf("  ceres iterations %d, outer iterations %d, final cost %.6g\n", sum.iterations,
              sum.outer_iterations, sum.final_cost);
  std::printf("  max limit violation %.4g m/s, max bound violation %.3g, kinematic residual %.3g\n",
              sum.max_limit_violation_mps, sum.max_bound_violation, sum.max_kinematic_residual);
  if (!profile.v_mps.empty()) {
    std::printf("  v: %.2f -> %.2f m/s, s: %.2f -> %.2f m, discomfort score %.4g m/s^2\n",
                profile.v_mps.front(), profile.v_mps.back(), profile.s_m.front(),
                profile.s_m.back(), planning::discomfortScore(profile.t_s, profile.a_mps2));
  }
}

/// Exit status 1 when the profile written is the braking profile (infeasible start or solver
/// failure).
void failUnlessPlanned(planning::PlanStatus status, const PlanStart& st,
                       const services::SrqConfig& cfg) {
  if (status == planning::PlanStatus::kInfeasibleStart) {
    std::fprintf(stderr,
                 "srq plan: infeasible start: from s0 = %.2f m at v0 = %.2f m/s the ego cannot "
                 "stay under the speed limit even braking at a_min %.1f m/s^2%s; the profile "
                 "written is that full-braking profile\n",
                 st.s0, st.v0, cfg.planner.a_min_mps2,
                 st.stop_s ? (" (the stop point at s = " + std::to_string(*st.stop_s) +
                              " m minus the stop margin is closer than the braking distance)")
                                 .c_str()
                           : "");
    throw ExitStatus{1};
  }
  if (status == planning::PlanStatus::kSolverFailure) {
    std::fprintf(stderr,
                 "srq plan: the optimiser failed; the profile written is the braking "
                 "fallback\n");
    throw ExitStatus{1};  // the files hold the braking fallback
  }
}

void runPlan(const PlanArgs& a) {
  std::string input_file;
  const std::optional<services::PlanInput> input = findPlanInput(a, &input_file);
  std::string config_file = a.config;
  if (config_file.empty() && input) {
    config_file = input->config;
  }
  services::SrqConfig cfg =
      config_file.empty() ? services::defaultConfig() : services::loadConfig(config_file);
  if (input) {
    const auto method = risk::parseRiskMethod(input->method);
    if (!method) {
      throw ConfigError(input_file + ": method: '" + input->method +
                        "' is not one of srq, particles, set-based");
    }
    cfg = cfg.forMethod(*method);
  }
  const PlanStart st = planStart(a, input, cfg);
  std::optional<Route> route;
  if (input) {
    route = routeOfPlanInput(*input, input_file);
  }
  const bool misregistered = input && input->status == "misregistered";
  std::vector<double> s_m;
  std::vector<double> vehicle_risk;
  std::vector<double> pedestrian_risk;
  if (!misregistered) {
    readRouteRisk(a.route_risk, s_m, vehicle_risk, pedestrian_risk);
  }
  const planning::SpeedLimitProfile limits =
      misregistered ? planning::stopLimits(std::min(0.0, st.s0), std::max(route->length_m(), st.s0),
                                           cfg.speed_limits)
                    : planning::computeSpeedLimits(s_m, vehicle_risk, pedestrian_risk, st.stop_s,
                                                   route ? &*route : nullptr, cfg.speed_limits);
  const planning::SpeedProfile profile = planning::planSpeedProfile(
      limits, planning::startFromMeasured(st.s0, st.v0, st.a0, cfg.planner), st.v_ref, cfg.planner);
  writePlanCsvFiles(a, profile, limits);

  if (input) {
    std::printf("plan input: %s (status %s, method %s, route of %zu lanes, %.1f m)\n",
                input_file.c_str(), input->status.c_str(), input->method.c_str(),
                input->route.size(), route->length_m());
  }
  std::printf("start: s0 = %.2f m, v0 = %.2f m/s, a0 = %.2f m/s^2\n", st.s0, st.v0, st.a0);
  printLimitsSummary(a, input, misregistered, s_m.size(), st, route.has_value(), limits);
  printPlanSummary(profile);
  std::printf("wrote %s%s%s\n", a.out.c_str(), a.limits_out.empty() ? "" : ", ",
              a.limits_out.c_str());
  std::fflush(stdout);
  if (misregistered) {
    std::fprintf(stderr, "srq plan: the plan input %s is misregistered: the plan is a stop\n",
                 input_file.c_str());
    throw ExitStatus{4};
  }
  failUnlessPlanned(profile.summary.status, st, cfg);
}

void addPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Speed limits from a route risk profile (clusters, paper eq. speed limit, stop point) and "
      "a piecewise-jerk speed plan with Ceres (paper IV-E); writes CSV and prints the summary. "
      "Reads plan_input.yaml beside the route risk (written by srq risk) for the start, stop "
      "point, route and config. Exit 1 if the start is infeasible or the optimiser failed (the "
      "profile is then the braking profile), 4 if the plan input is misregistered.");
  cmd->add_option("--route-risk", args->route_risk,
                  "route risk CSV (header s_m,vehicle_risk,pedestrian_risk,risk or s_m,risk)")
      ->required();
  cmd->add_option("--v0", args->v0_mps,
                  "[m/s] ego speed at the start (default: the plan input's; required without)");
  cmd->add_option("--a0", args->a0_mps2,
                  "[m/s^2] ego acceleration at the start (default: the plan input's, else 0)");
  cmd->add_option("--v-ref", args->v_ref_mps,
                  "[m/s] reference (cruise) speed (default: planning.optimizer.v_ref_mps)");
  cmd->add_option("--config", args->config, "srq YAML config (default: built-in defaults)");
  cmd->add_option("--out", args->out, "profile CSV: t_s,s_m,v_mps,a_mps2,j_mps3")->required();
  cmd->add_option("--limits-out", args->limits_out, "combined limit CSV: s_m,v_limit_mps");
  cmd->add_option("--s0", args->s0_m,
                  "[m] ego route s at the start, same s as the risk rows (default: the plan "
                  "input's, else 0)");
  cmd->add_option("--stop-s", args->stop_s_m,
                  "[m] route s of the static phantom vehicle's stop point (default: the plan "
                  "input's, else none)");
  cmd->add_option("--plan-input", args->plan_input,
                  "plan_input.yaml (default: beside --route-risk if it exists)");
  cmd->add_flag("--no-plan-input", args->no_plan_input,
                "ignore plan_input.yaml: no route (road limit only), s0 = 0 unless given");
  cmd->callback([args] { runPlan(*args); });
}

const CommandRegistrar kRegistrar{40, "plan", &addPlanCommand};

}  // namespace
}  // namespace srq::cli

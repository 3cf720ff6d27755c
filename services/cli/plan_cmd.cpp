// `srq plan`: speed limits from a route risk profile and the Ceres piecewise-jerk speed plan
// (paper IV-E), as CSV files.
//
//   srq plan --route-risk route_risk.csv --v0 V [--a0 A] [--v-ref V] [--config F]
//            --out profile.csv [--limits-out limits.csv] [--s0 S] [--stop-s S]
//
// route_risk.csv: header `s_m,risk` (as written by `srq risk`), one row per route sample.
// profile.csv: `t_s,s_m,v_mps,a_mps2,j_mps3`; limits.csv: `s_m,v_limit_mps` (combined limit).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/errors.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/config.hpp"

namespace srq::cli {
namespace {

struct PlanArgs {
  std::string route_risk;
  double v0_mps = 0.0;
  double a0_mps2 = 0.0;
  std::optional<double> v_ref_mps;
  std::string config;
  std::string out;
  std::string limits_out;
  double s0_m = 0.0;
  std::optional<double> stop_s_m;
};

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

/// Reads `s_m,risk` rows. @throws IoError / ParseError / ValidationError naming file and line.
void readRouteRisk(const std::string& file, std::vector<double>& s_m, std::vector<double>& risk) {
  std::ifstream in(file);
  if (!in) {
    throw IoError(file + ": cannot open route risk file");
  }
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = file + ":" + std::to_string(line_no);
    if (trim(line).empty()) continue;
    if (!header) {
      std::string h = trim(line);
      if (h.size() >= 3 && static_cast<unsigned char>(h[0]) == 0xEF) h = h.substr(3);  // UTF-8 BOM
      if (h != "s_m,risk") {
        throw ParseError(where + ": expected header 's_m,risk', got '" + h + "'");
      }
      header = true;
      continue;
    }
    const auto comma = line.find(',');
    if (comma == std::string::npos || line.find(',', comma + 1) != std::string::npos) {
      throw ParseError(where + ": expected 2 columns 's_m,risk'");
    }
    const double s = parseNumber(line.substr(0, comma), where, "s_m");
    const double r = parseNumber(line.substr(comma + 1), where, "risk");
    if (r < 0.0) {
      throw ValidationError(where + ": risk must be >= 0");
    }
    if (!s_m.empty() && s < s_m.back()) {
      throw ValidationError(where + ": s_m decreases (rows must be in route order)");
    }
    s_m.push_back(s);
    risk.push_back(r);
  }
  if (!header) {
    throw ParseError(file + ": empty file, expected header 's_m,risk'");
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

void runPlan(const PlanArgs& a) {
  const services::SrqConfig cfg =
      a.config.empty() ? services::defaultConfig() : services::loadConfig(a.config);
  if (!std::isfinite(a.v0_mps) || a.v0_mps < 0.0) {
    throw InvalidArgument("--v0: must be finite and >= 0");
  }
  if (!std::isfinite(a.a0_mps2) || !std::isfinite(a.s0_m)) {
    throw InvalidArgument("--a0 / --s0: must be finite");
  }
  const double v_ref = a.v_ref_mps.value_or(cfg.planner.v_ref_mps);
  if (!std::isfinite(v_ref) || v_ref < 0.0) {
    throw InvalidArgument("--v-ref: must be finite and >= 0");
  }
  std::vector<double> s_m, risk;
  readRouteRisk(a.route_risk, s_m, risk);
  const planning::SpeedLimitProfile limits =
      planning::computeSpeedLimits(s_m, risk, a.stop_s_m, nullptr, cfg.speed_limits);
  const planning::SpeedProfile profile = planning::planSpeedProfile(
      limits, planning::PlannerState{a.s0_m, a.v0_mps, a.a0_mps2}, v_ref, cfg.planner);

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

  const planning::PlannerSummary& sum = profile.summary;
  std::printf("route risk: %zu samples from %s, %zu clusters", s_m.size(), a.route_risk.c_str(),
              limits.clusters.size());
  if (a.stop_s_m) std::printf(", stop point at s = %.2f m", *a.stop_s_m);
  std::printf("\n");
  for (const planning::RiskCluster& c : limits.clusters) {
    std::printf("  cluster s = [%.2f, %.2f] m, p_c = %.2f m, r_c = %.6g, ", c.s_begin_m, c.s_end_m,
                c.weighted_s_m, c.total_risk);
    if (c.hasLimit()) {
      std::printf("limit %.2f m/s on [%.2f, %.2f] m\n", c.v_limit_mps, c.apply_begin_m,
                  c.apply_end_m);
    } else {
      std::printf("no limit (r_c < c_th_min)\n");
    }
  }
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
  std::printf("wrote %s%s%s\n", a.out.c_str(), a.limits_out.empty() ? "" : ", ",
              a.limits_out.c_str());
  if (sum.status == planning::PlanStatus::kSolverFailure) {
    throw ExitStatus{1};  // the files hold the braking fallback
  }
}

void addPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Speed limits from a route risk profile (clusters, paper eq. speed limit, stop point) and "
      "a piecewise-jerk speed plan with Ceres (paper IV-E); writes CSV and prints the summary. "
      "Exit 1 if the optimiser failed (the profile is then the braking fallback).");
  cmd->add_option("--route-risk", args->route_risk, "route risk CSV with header s_m,risk")
      ->required();
  cmd->add_option("--v0", args->v0_mps, "[m/s] ego speed at the start")->required();
  cmd->add_option("--a0", args->a0_mps2, "[m/s^2] ego acceleration at the start")
      ->capture_default_str();
  cmd->add_option("--v-ref", args->v_ref_mps,
                  "[m/s] reference (cruise) speed (default: planning.optimizer.v_ref_mps)");
  cmd->add_option("--config", args->config, "srq YAML config (default: built-in defaults)");
  cmd->add_option("--out", args->out, "profile CSV: t_s,s_m,v_mps,a_mps2,j_mps3")->required();
  cmd->add_option("--limits-out", args->limits_out, "combined limit CSV: s_m,v_limit_mps");
  cmd->add_option("--s0", args->s0_m, "[m] ego route s at the start (same s as the risk rows)")
      ->capture_default_str();
  cmd->add_option("--stop-s", args->stop_s_m,
                  "[m] route s of the static phantom vehicle's stop point, if any");
  cmd->callback([args] { runPlan(*args); });
}

const CommandRegistrar kRegistrar{40, "plan", &addPlanCommand};

}  // namespace
}  // namespace srq::cli

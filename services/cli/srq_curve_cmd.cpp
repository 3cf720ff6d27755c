// `srq srq-curve`: the SRQ curve g(s) and o(s) of one dynamic PVS as CSV (paper IV-C), for plots
// and for checking the closed form by hand.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/risk/srq.hpp"
#include "srq/services/cli_registry.hpp"
#include "srq/services/csv.hpp"

namespace srq::cli {
namespace {

struct CurveArgs {
  double s_start_m = 0.0;
  double s_end_m = 10.0;
  double v_max_mps = 12.5;
  double t_pred_s = 3.0;
  double step_m = 0.5;
};

void runCurve(const CurveArgs& a) {
  if (!(a.step_m > 0.0) || !std::isfinite(a.step_m)) {
    throw InvalidArgument("--step: must be > 0");
  }
  if (!(a.s_end_m >= a.s_start_m)) {
    throw InvalidArgument("--se: must be >= --ss");
  }
  if (!(a.v_max_mps > 0.0) || !(a.t_pred_s > 0.0)) {
    throw InvalidArgument("--vmax and --t-pred: must be > 0");
  }
  const double s_last = a.s_end_m + a.v_max_mps * a.t_pred_s;
  const auto n = static_cast<long>(std::floor((s_last - a.s_start_m) / a.step_m + 1e-9));
  if (n > 10000000) {
    throw InvalidArgument("--step: more than 1e7 rows");
  }
  // Every column at round-trip precision: g recomputed from the printed s is the printed g.
  std::fputs("s,g,o\n", stdout);
  auto row = [&a](double s) {
    const std::string line =
        services::csvLine({s, risk::srqG(s, a.s_start_m, a.s_end_m, a.v_max_mps, a.t_pred_s),
                           risk::srqO(s, a.s_start_m, a.s_end_m, a.v_max_mps, a.t_pred_s)});
    std::fputs(line.c_str(), stdout);
  };
  for (long i = 0; i <= n; ++i) {
    row(a.s_start_m + static_cast<double>(i) * a.step_m);
  }
  // The support's end when the step does not land on it.
  if (a.s_start_m + static_cast<double>(n) * a.step_m < s_last - 1e-9) {
    row(s_last);
  }
}

void addCurveCommand(CLI::App& app) {
  auto args = std::make_shared<CurveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "srq-curve",
      "Print the SRQ curve of one dynamic PVS [s_s, s_e] as CSV (s,g,o) from s_s to "
      "s_e + v_max T (paper IV-C: g(s) general closed form, o(s) = (s_e - s_s) g(s))");
  cmd->add_option("--ss", args->s_start_m, "[m] s_s, upstream end of the PVS")->required();
  cmd->add_option("--se", args->s_end_m, "[m] s_e, downstream end of the PVS")->required();
  cmd->add_option("--vmax", args->v_max_mps, "[m/s] phantom maximum speed v_max")->required();
  cmd->add_option("--t-pred", args->t_pred_s, "[s] prediction horizon T_pred")->required();
  cmd->add_option("--step", args->step_m, "[m] s step of the rows")->capture_default_str();
  cmd->callback([args] { runCurve(*args); });
}

const CommandRegistrar kRegistrar{20, "srq-curve", &addCurveCommand};

}  // namespace
}  // namespace srq::cli

// SPDX-License-Identifier: GPL-3.0-or-later
// workspan tps fit: fit the spline of section II to landmark pairs and write a mapping file.
#include <cstdio>
#include <future>
#include <iostream>
#include <system_error>

#include "cli/command.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "io/points.h"
#include "mapping/mapping_file.h"
#include "pipeline/pipeline.h"
#include "tps/spline.h"

namespace workspan::cli {
namespace {

struct TpsFitOptions {
  std::string source;
  std::string target;
  std::string kernel = "paper";
  double support = 0.0;
  double lambda = 0.0;
  std::string solver = "nullspace";
  std::string precision = "auto";
  std::string out;
  CLI::Option* support_flag = nullptr;
  CLI::Option* solver_flag = nullptr;
  CLI::Option* precision_flag = nullptr;
};

/// A flag the chosen fit does not use was ignored (`--kernel paper --support 0.1`): the
/// support is the Wendland kernel's, whose sparse fit (CHOLMOD) takes neither --solver nor
/// --precision, and the LU solver is always double.
void check_fit_flags(const TpsFitOptions& o) {
  const std::string kernel = "--kernel " + o.kernel;
  if (o.kernel == "wendland") {
    refuse_unused_flag(o.solver_flag, "--solver", "--kernel paper or biharmonic", kernel);
    refuse_unused_flag(o.precision_flag, "--precision", "--kernel paper or biharmonic", kernel);
  } else {
    refuse_unused_flag(o.support_flag, "--support", "--kernel wendland", kernel);
  }
  if (o.solver == "lu")
    refuse_unused_flag(o.precision_flag, "--precision", "--solver nullspace", "--solver lu");
}

void run_tps_fit(const TpsFitOptions& o) {
  check_fit_flags(o);
  OutputTransaction tx;  // stage first: a bad output path fails before any work
  const auto out = tx.stage(o.out);
  FitOptions fit;
  if (!parse_kernel(o.kernel.c_str(), fit.kernel)) {
    throw InputError("unknown kernel '" + o.kernel + "'; use paper, biharmonic or wendland");
  }
  fit.support = o.support;
  fit.lambda = o.lambda;
  fit.solver = o.solver == "lu" ? Solver::LU : Solver::NullSpace;
  fit.precision = o.precision == "double" ? Precision::Double : Precision::Auto;
  const Eigen::MatrixX3d S = read_points(o.source);
  const Eigen::MatrixX3d T = read_points(o.target);
  if (S.rows() != T.rows()) {
    throw InputError("'" + o.source + "' has " + std::to_string(S.rows()) + " points but '" +
                     o.target + "' has " + std::to_string(T.rows()) +
                     "; row i of the source must pair with row i of the target");
  }
  // dense, or CHOLMOD for Wendland; a refusal of the pairs names the two files they came from
  check_fit_options(fit);
  const ThinPlateSpline g = [&] {
    const std::string pairs = "the landmark pairs of '" + o.source + "' and '" + o.target + "': ";
    try {
      return fit_spline(S, T, fit);
    } catch (const InputError& e) {
      throw InputError(pairs + e.raw());
    } catch (const ComputeError& e) {
      throw ComputeError(pairs + e.raw());
    }
  }();
  // The landmark residuals (an evaluation of g at every source) are checked on another thread
  // while the file is written and synced; where the system refuses the thread, after them.
  const auto max_residual = [&g] { return g.landmark_residuals().rowwise().norm().maxCoeff(); };
  std::future<double> checking;
  try {
    checking = std::async(std::launch::async, max_residual);
  } catch (const std::system_error&) {
  }
  write_mapping(out, g);
  tx.commit();
  const double residual = checking.valid() ? checking.get() : max_residual();
  const std::string factor =
      g.refinement_steps() > 0
          ? " (float factor, " + std::to_string(g.refinement_steps()) + " refinement steps)"
          : "";
  std::printf(
      "tps fit: %lld landmark pairs (%lld centres), kernel %s, lambda %.6g\n"
      "  max landmark residual %.3g m, bending energy %.6g, condition estimate %.3g%s\n"
      "  wrote %s\n",
      static_cast<long long>(S.rows()), static_cast<long long>(g.centre_count()),
      kernel_name(fit.kernel), fit.lambda, residual, g.bending_energy(), g.condition_estimate(),
      factor.c_str(), o.out.c_str());
}

void add_tps(CLI::App& app) {
  CLI::App* tps = app.add_subcommand("tps", "the thin plate spline (section II)");
  tps->require_subcommand(1);
  auto opts = std::make_shared<TpsFitOptions>();
  CLI::App* fit = tps->add_subcommand(
      "fit", "fit a spline to landmark pairs (row i of --source maps to row i of --target)");
  fit->add_option("--source", opts->source, std::string("master landmarks, ") + kPointFileHelp)
      ->required();
  fit->add_option("--target", opts->target, std::string("slave landmarks, ") + kPointFileHelp)
      ->required();
  fit->add_option("--kernel", opts->kernel,
                  "paper: U = r^2 ln r^2 (eq. 3, default); biharmonic: U = r (the 3D minimiser "
                  "of eq. 1); wendland: compact support --support")
      ->check(CLI::IsMember({"paper", "biharmonic", "wendland"}));
  opts->support_flag =
      fit->add_option("--support", opts->support, "wendland support radius, metres");
  fit->add_option("--lambda", opts->lambda, "smoothing >= 0 (0 interpolates the landmarks)");
  opts->solver_flag =
      fit->add_option("--solver", opts->solver,
                      "nullspace (QR projection + Cholesky, default) or lu (the paper's L^-1 Q)")
          ->check(CLI::IsMember({"nullspace", "lu"}));
  opts->precision_flag =
      fit->add_option("--precision", opts->precision,
                      "auto (default: from 1,000 landmarks the nullspace Cholesky is factored in "
                      "float and refined in double, where the system is well enough conditioned) "
                      "or double")
          ->check(CLI::IsMember({"auto", "double"}));
  fit->add_option("-o,--out", opts->out, "mapping file to write (JSON)")
      ->required()
      ->each(output_extension("-o", ".json", "a JSON mapping file"));
  fit->callback([opts] { run_tps_fit(*opts); });
}

const CommandRegistration tps_registration{300, &add_tps};

}  // namespace
}  // namespace workspan::cli

// SPDX-License-Identifier: GPL-3.0-or-later
// workspan apply: send points through a mapping file's spline (and its Jacobian).
#include "cli/command.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "io/points.h"
#include "tps/mapping_file.h"
#include "tps/spline.h"

namespace workspan::cli {
namespace {

struct ApplyOptions {
  std::string mapping;
  std::string in;
  std::string out;
  bool jacobian = false;
};

void run_apply(const ApplyOptions& o) {
  OutputTransaction tx;
  const auto out = tx.stage(o.out);
  const ThinPlateSpline g = read_mapping(o.mapping);
  const Eigen::MatrixX3d P = read_points(o.in);
  std::vector<std::string> columns{"x", "y", "z"};
  Eigen::MatrixXd values(P.rows(), o.jacobian ? 12 : 3);
  values.leftCols<3>() = g.evaluate(P);
  if (o.jacobian) {
    for (int r = 1; r <= 3; ++r)
      for (int c = 1; c <= 3; ++c) columns.push_back("j" + std::to_string(r) + std::to_string(c));
    values.rightCols<9>() = g.evaluate_jacobians(P);
  }
  if (!values.allFinite()) {
    throw ComputeError("the mapping '" + o.mapping + "' gives non-finite values on '" + o.in +
                       "'; check the points and the mapping file");
  }
  write_csv(out, columns, values);
  tx.commit();
}

void add_apply(CLI::App& app) {
  auto opts = std::make_shared<ApplyOptions>();
  CLI::App* cmd =
      app.add_subcommand("apply", "map points through a mapping file: x,y,z = g(p) per row");
  cmd->add_option("mapping", opts->mapping, "mapping file (JSON) from 'tps fit' or 'map'")
      ->required();
  cmd->add_option("--in", opts->in, std::string("points to map, ") + kPointFileHelp)->required();
  cmd->add_option("-o,--out", opts->out, "output CSV: x,y,z (and j11..j33 with --jacobian)")
      ->required();
  cmd->add_flag("--jacobian", opts->jacobian, "also write dg/dx, row-major, as j11,j12,...,j33");
  cmd->callback([opts] { run_apply(*opts); });
}

const CommandRegistration registration{310, &add_apply};

}  // namespace
}  // namespace workspan::cli

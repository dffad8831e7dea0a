// SPDX-License-Identifier: GPL-3.0-or-later
// workspan apply: send points through a mapping file's mapping, any model (and its Jacobian),
// optionally clamped into the slave boundary.
#include <iostream>
#include <optional>

#include "cli/command.h"
#include "cli/slave_clamp.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "io/points.h"
#include "mapping/clamp.h"
#include "mapping/mapping_file.h"
#include "tps/sparse/sparse_evaluator.h"
#include "tps/spline.h"

namespace workspan::cli {
namespace {

struct ApplyOptions {
  std::string mapping;
  std::string in;
  std::string out;
  bool jacobian = false;
  bool clamp = false;
  std::string boundary;
};

void run_apply(const ApplyOptions& o) {
  OutputTransaction tx;
  const auto out = tx.stage(o.out);
  const MappingFile file = read_mapping_file(o.mapping);
  const Mapping& g = file.mapping;
  SlaveClamp slave = slave_clamp(o.clamp, o.boundary, file, o.mapping);
  std::optional<BoundaryClamp>& clamp = slave.clamp;
  const Eigen::MatrixX3d P = read_points(o.in);
  // A compactly supported (Wendland) map of many landmarks visits only the centres near
  // each point; the other kernels are global and go through the spline itself.
  std::optional<SparseSplineEvaluator> sparse;
  if (g.tps() && g.tps()->kernel() == Kernel::Wendland) sparse.emplace(*g.tps());
  std::vector<std::string> columns{"x", "y", "z"};
  Eigen::MatrixXd values(P.rows(), o.jacobian ? 12 : 3);
  values.leftCols<3>() = sparse ? sparse->evaluate(P) : g.evaluate(P);
  if (o.jacobian) {
    // The Jacobian is the mapping's, dg/dx at p, also where the output is clamped.
    for (int r = 1; r <= 3; ++r)
      for (int c = 1; c <= 3; ++c) columns.push_back("j" + std::to_string(r) + std::to_string(c));
    values.rightCols<9>() = sparse ? sparse->evaluate_jacobians(P) : g.evaluate_jacobians(P);
  }
  // Before the clamp, which would put an infinite point somewhere on the boundary.
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    if (!values.row(i).allFinite()) {
      throw ComputeError("the mapping '" + o.mapping + "' gives non-finite values at row " +
                         std::to_string(i + 1) + " of '" + o.in +
                         "'; check the points and the mapping file");
    }
  }
  if (clamp) {
    Eigen::Index moved = 0;
    values.leftCols<3>() = clamp->clamp(Eigen::MatrixX3d(values.leftCols<3>()), &moved);
    std::cout << "apply: clamped " << moved << " of " << P.rows()
              << " points onto the slave boundary " << slave.source << "\n";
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
      ->required()
      ->each(output_extension("-o", ".csv", "CSV"));
  cmd->add_flag("--jacobian", opts->jacobian, "also write dg/dx, row-major, as j11,j12,...,j33");
  cmd->add_flag("--clamp", opts->clamp,
                "move every output outside the slave boundary onto its closest boundary point; "
                "the boundary is the one a mapping file from 'map' carries, or --boundary");
  cmd->add_option("--boundary", opts->boundary,
                  "slave boundary mesh for --clamp (closed: .ply .off .obj .stl .gltf .glb); "
                  "needed for a mapping from 'tps fit', and wins over the boundary a mapping "
                  "from 'map' carries");
  cmd->callback([opts] { run_apply(*opts); });
}

const CommandRegistration apply_registration{310, &add_apply};

}  // namespace
}  // namespace workspan::cli

// SPDX-License-Identifier: GPL-3.0-or-later
// workspan boundary: a workspace boundary mesh from demonstration samples (section III-A).
#include <chrono>
#include <nlohmann/json.hpp>
#include <tuple>

#include "boundary/boundary.h"
#include "cli/command.h"
#include "common/error.h"
#include "common/output.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "mesh/exact/measures.h"
#include "pipeline/reports.h"

namespace workspan::cli {
namespace {

struct BoundaryCommand {
  std::string method = "slices";
  std::string in;
  std::string out;
  std::string axis = "z";
  std::string hull = "qhull";
  double slice_thickness = 0.0;
  double alpha = 0.0;
  double offset = 0.0;
  double alpha_fraction = 0.0;
  double offset_fraction = 0.0;
  std::string report;
  bool binary = false;
  // The flags of one method: each is refused with another (check_method_flags).
  CLI::Option* axis_flag = nullptr;
  CLI::Option* slice_thickness_flag = nullptr;
  CLI::Option* alpha_flag = nullptr;
  CLI::Option* offset_flag = nullptr;
  CLI::Option* alpha_fraction_flag = nullptr;
  CLI::Option* offset_fraction_flag = nullptr;
  CLI::Option* hull_flag = nullptr;
};

/// A flag of another method than --method was ignored (`--method convex --slice-thickness 0.01`
/// wrote the hull), and alpha-wrap took --alpha over --alpha-fraction given with it.
void check_method_flags(const BoundaryCommand& c) {
  const std::string chosen = "--method " + c.method;
  if (c.method != "slices") {
    refuse_unused_flag(c.axis_flag, "--axis", "--method slices", chosen);
    refuse_unused_flag(c.slice_thickness_flag, "--slice-thickness", "--method slices", chosen);
  }
  if (c.method != "convex") refuse_unused_flag(c.hull_flag, "--hull", "--method convex", chosen);
  if (c.method != "alpha-shape" && c.method != "alpha-wrap") {
    refuse_unused_flag(c.alpha_flag, "--alpha", "--method alpha-shape or alpha-wrap", chosen);
  }
  if (c.method != "alpha-wrap") {
    refuse_unused_flag(c.offset_flag, "--offset", "--method alpha-wrap", chosen);
    refuse_unused_flag(c.alpha_fraction_flag, "--alpha-fraction", "--method alpha-wrap", chosen);
    refuse_unused_flag(c.offset_fraction_flag, "--offset-fraction", "--method alpha-wrap", chosen);
  }
  for (const auto& [value, fraction, name] :
       {std::tuple{c.alpha_flag, c.alpha_fraction_flag, "alpha"},
        std::tuple{c.offset_flag, c.offset_fraction_flag, "offset"}}) {
    if (value->count() > 0 && fraction->count() > 0) {
      throw InputError(std::string("--") + name + " and --" + name +
                       "-fraction both set alpha-wrap's " + name + "; give one of them");
    }
  }
}

void run_boundary(const BoundaryCommand& c) {
  check_method_flags(c);
  OutputTransaction tx;  // stage first: a bad output path fails before any work
  const auto mesh_path = tx.stage(c.out);
  std::filesystem::path report_path;
  if (!c.report.empty()) report_path = tx.stage(c.report);

  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::MatrixX3d samples = read_points(c.in);
  const double read_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  BoundaryOptions o;
  o.method = parse_boundary_method(c.method);
  o.axis = c.axis == "x" ? SliceAxis::X : SliceAxis::Z;
  o.hull = c.hull == "cgal" ? HullEngine::Cgal : HullEngine::Qhull;
  o.slice_thickness = c.slice_thickness;
  if (o.method == BoundaryMethod::AlphaShape) o.alpha = c.alpha;
  if (o.method == BoundaryMethod::AlphaWrap) {
    o.wrap_alpha = c.alpha;
    o.wrap_offset = c.offset;
    if (c.alpha_fraction != 0.0) o.wrap_alpha_fraction = c.alpha_fraction;
    if (c.offset_fraction != 0.0) o.wrap_offset_fraction = c.offset_fraction;
  }
  Boundary b;
  try {
    b = compute_boundary(samples, o);
  } catch (const InputError& e) {
    throw InputError("'" + c.in + "': " + e.raw());
  } catch (const ComputeError& e) {
    throw ComputeError("'" + c.in + "': " + e.raw());
  }

  PlyWriteOptions ply;
  ply.binary = c.binary;
  write_mesh_ply(mesh_path, b.mesh, ply);
  if (!report_path.empty()) {
    nlohmann::json j =
        nlohmann::json::parse(boundary_report_json(b, measure_boundary(b, samples), samples));
    j["input"] = c.in;
    j["output"] = c.out;
    j["seconds"]["read"] = read_seconds;
    write_text_file(report_path, j.dump(2) + "\n");
  }
  tx.commit();
}

void add_boundary(CLI::App& app) {
  auto c = std::make_shared<BoundaryCommand>();
  CLI::App* cmd =
      app.add_subcommand("boundary", "workspace boundary (closed mesh) of demonstration samples");
  cmd->add_option("--method", c->method,
                  "slices (the paper's stacked 2D hulls), convex (3D hull), alpha-shape, "
                  "alpha-wrap")
      ->required()
      ->check(CLI::IsMember({"slices", "convex", "alpha-shape", "alpha-wrap"}));
  cmd->add_option("--in", c->in, kPointFileHelp)->required();
  cmd->add_option("-o,--out", c->out, "output boundary mesh (.ply, double precision)")
      ->required()
      ->each(output_extension("-o", ".ply", "a PLY mesh"));
  c->axis_flag = cmd->add_option("--axis", c->axis, "slices: z (horizontal bands) or x (vertical)")
                     ->check(CLI::IsMember({"z", "x"}));
  c->slice_thickness_flag =
      cmd->add_option("--slice-thickness", c->slice_thickness,
                      "slices: band thickness H in metres (default: from the data, recorded in "
                      "the report; at most 100)")
          ->each(finite_number("--slice-thickness", 100.0));
  c->alpha_flag =
      cmd->add_option(
             "--alpha", c->alpha,
             "alpha-shape: squared radius in m^2, at most 1e6 (default: 8 x CGAL's optimal); "
             "alpha-wrap: radius in metres (default: 1/20 of the bounding-box diagonal; at "
             "most 10 diagonals)")
          ->each(finite_number("--alpha", 1e6));
  c->offset_flag =
      cmd->add_option("--offset", c->offset,
                      "alpha-wrap: offset in metres (default: 1/600 of the bounding-box diagonal; "
                      "at most 1 diagonal)")
          ->each(finite_number("--offset", 1e3));
  c->alpha_fraction_flag =
      cmd->add_option("--alpha-fraction", c->alpha_fraction,
                      "alpha-wrap: alpha as a fraction of the bounding-box diagonal, in (0, 10]")
          ->each(finite_number("--alpha-fraction", 10.0));
  c->offset_fraction_flag =
      cmd->add_option("--offset-fraction", c->offset_fraction,
                      "alpha-wrap: offset as a fraction of the bounding-box diagonal, in (0, 1]")
          ->each(finite_number("--offset-fraction", 1.0));
  c->hull_flag =
      cmd->add_option("--hull", c->hull, "convex: qhull (default, faster) or cgal (convex_hull_3)")
          ->check(CLI::IsMember({"qhull", "cgal"}));
  cmd->add_option("--report", c->report,
                  "JSON report: volume, area, counts, parameters, timing, fraction of samples "
                  "inside, skipped bands")
      ->each(output_extension("--report", ".json", "JSON"));
  cmd->add_flag("--binary", c->binary, "write binary PLY (default ASCII, exact doubles)");
  cmd->callback([c] { run_boundary(*c); });
}

const CommandRegistration boundary_registration{300, &add_boundary};

}  // namespace
}  // namespace workspan::cli

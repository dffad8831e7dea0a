// SPDX-License-Identifier: GPL-3.0-or-later
// fig6_contours: the paper's Figure 6 without a user. In the paper a user traced the object's
// contours at several heights through the mapping (and, in scenario 3, straight lines, which
// stayed straight in the middle of the workspace and bent near its boundary); it shows plots
// only. Here:
//
//  - contours: for each scenario and variant, horizontal loops at 4 heights are pulled back
//    through g with the inverse (mapping/inverse.h, invert_path: each point starts from the
//    previous solution), which gives the master path the patient would have to move. Two loops
//    a height: on the object's wall (from the slave truth, slightly inside it: what the paper's
//    user traced) and just inside the computed slave boundary (what g was fitted to reach; a
//    45 s demonstration does not reach every wall). Tabulated per height: convergence,
//    |g(x) - y|, path lengths, whether the path stays inside the master boundary, and how the
//    inverse behaved where g folds (det dg/dx <= 0);
//  - lines (scenario 3): a grid of straight master lines through the master workspace, mapped
//    forward through g; each line's largest deviation from its chord, relative to the chord's
//    length, against the line's distance from the workspace centre.
//
// Every mapping model side by side, as in fig5_pipeline: the paper preset (its thin plate
// spline: the paper's figure) and the recommended preset with each model (radial, its default;
// flow; tps), one folder per variant named <preset>_<model>. The inverse works for every model
// (mapping/inverse.h, Mapping overloads; for the radial model inverse_start is already exact).
// Every variant keeps its map where it folds (allow_folds): the folds are measured.
// Demonstrations as in tab_map and fig5_pipeline (master seed 1, slave seed 2).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "boundary/boundary.h"
#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "experiments/experiment.h"
#include "experiments/figure_variants.h"
#include "experiments/table.h"
#include "io/mesh_io.h"
#include "landmarks/normalisation.h"
#include "landmarks/ray_cast.h"
#include "mapping/clamp.h"
#include "mapping/inverse.h"
#include "pipeline/export.h"
#include "pipeline/pipeline.h"

namespace workspan::experiments {
namespace {

namespace fs = std::filesystem;
struct Scenario {
  std::string label;
  std::string folder;
  std::string master;
  std::string slave;
  bool lines = false;  ///< also the straight lines (scenario 3, Figure 6 (d))
};

constexpr int kHeights = 4;             ///< contour heights, at 1/5 .. 4/5 of the object's height
constexpr int kContourPoints = 180;     ///< points per contour (2 degrees apart)
constexpr double kWallFraction = 0.9;   ///< contour at 90 % of the way from the axis to the wall
constexpr int kLineOffsets = 9;         ///< lines per direction, offsets -kLineReach .. kLineReach
constexpr double kLineReach = 0.8;      ///< outermost offset, as a fraction of the hull's reach
constexpr double kInnerLines = 0.2;     ///< |offset| <= this: a line near the centre
constexpr double kOuterLines = 0.6;     ///< |offset| >= this: a line near the boundary
constexpr int kLinePoints = 101;        ///< points per line
constexpr double kLineEndInset = 0.02;  ///< each line ends 2 % of its length inside the hull

constexpr std::uint64_t kMasterSeed = 1;
constexpr std::uint64_t kSlaveSeed = 2;

Eigen::MatrixX3d demonstration(const std::string& scenario, std::uint64_t seed) {
  demo::SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  return demo::simulate(o).positions;
}

/// Length of the closed polygon through the rows of P.
double loop_length(const Eigen::MatrixX3d& P) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) s += (P.row((i + 1) % P.rows()) - P.row(i)).norm();
  return s;
}

/// Where contours are taken: heights at 1/5 .. 4/5 of the object's height, around the
/// vertical axis through the centre of its bounding box.
struct ContourFrame {
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();  ///< x, y of the axis (metres)
  std::vector<double> heights;                     ///< z of each loop (metres)
};

ContourFrame contour_frame(const TriangleMesh& truth) {
  const Eigen::Vector3d lo = truth.V.colwise().minCoeff(), hi = truth.V.colwise().maxCoeff();
  ContourFrame f;
  f.axis = 0.5 * (lo + hi).head<2>();
  for (int h = 0; h < kHeights; ++h)
    f.heights.push_back(lo.z() + (hi.z() - lo.z()) * (h + 1) / (kHeights + 1));
  return f;
}

/// Horizontal loops just inside a closed surface: at each height, the ray from the axis
/// outward at every angle, stopped at kWallFraction of the way to where it leaves `surface`.
/// @return kHeights blocks of kContourPoints rows, the loops in order of height
Eigen::MatrixX3d contours_inside(const TriangleMesh& surface, const ContourFrame& f,
                                 const std::string& what) {
  const BoundaryRayCaster caster(surface);
  const double reach = (surface.V.colwise().maxCoeff() - surface.V.colwise().minCoeff()).norm();
  Eigen::MatrixX3d C(kHeights * kContourPoints, 3);
  for (int h = 0; h < kHeights; ++h) {
    const Eigen::Vector3d axis(f.axis.x(), f.axis.y(), f.heights[std::size_t(h)]);
    for (int j = 0; j < kContourPoints; ++j) {
      const double a = 2.0 * std::numbers::pi * j / kContourPoints;
      const RayHit hit = caster.cast(axis, Eigen::Vector3d(std::cos(a), std::sin(a), 0), reach);
      if (!hit.hit) {
        throw ComputeError("fig6_contours: a contour ray at height " + format_fixed(axis.z(), 6) +
                           " m missed " + what);
      }
      C.row(h * kContourPoints + j) = (axis + kWallFraction * (hit.point - axis)).transpose();
    }
  }
  return C;
}

/// Closed loops of `count` points each, consecutive rows joined; an edge is left out when
/// either end is not kept.
Eigen::MatrixX2i loop_edges(Eigen::Index loops, Eigen::Index count, const std::vector<bool>& kept) {
  std::vector<Eigen::Vector2i> e;
  for (Eigen::Index l = 0; l < loops; ++l)
    for (Eigen::Index j = 0; j < count; ++j) {
      const Eigen::Index a = l * count + j, b = l * count + (j + 1) % count;
      if (kept.empty() || (kept[std::size_t(a)] && kept[std::size_t(b)]))
        e.emplace_back(int(a), int(b));
    }
  Eigen::MatrixX2i E(Eigen::Index(e.size()), 2);
  for (std::size_t i = 0; i < e.size(); ++i) E.row(Eigen::Index(i)) = e[i].transpose();
  return E;
}

/// Open polylines of `count` points each.
Eigen::MatrixX2i line_edges(Eigen::Index lines, Eigen::Index count) {
  Eigen::MatrixX2i E(lines * (count - 1), 2);
  for (Eigen::Index l = 0; l < lines; ++l)
    for (Eigen::Index j = 0; j + 1 < count; ++j)
      E.row(l * (count - 1) + j) << int(l * count + j), int(l * count + j + 1);
  return E;
}

/// How the inverse did on one contour, in words for the table.
std::string fold_behaviour(const InversePath& p) {
  Eigen::Index stalled = 0, out_of_iterations = 0;
  double worst_failed = 0.0;
  for (const InverseResult& r : p.points) {
    if (r.converged) continue;
    (r.status == InverseStatus::Stalled ? stalled : out_of_iterations) += 1;
    worst_failed = std::max(worst_failed, r.residual);
  }
  std::vector<std::string> parts;
  if (p.folded > 0) {
    parts.push_back(std::to_string(p.folded) + " solved where det <= 0 (a mirrored branch)");
  }
  if (stalled > 0) {
    parts.push_back(std::to_string(stalled) + " stalled at a local minimum of |g - y| (up to " +
                    format_fixed(1000 * worst_failed, 1) + " mm)");
  }
  if (out_of_iterations > 0) {
    parts.push_back(std::to_string(out_of_iterations) + " ran out of iterations");
  }
  if (parts.empty()) return "every point solved where det > 0";
  std::string s = parts[0];
  for (std::size_t i = 1; i < parts.size(); ++i) s += "; " + parts[i];
  return s;
}

/// The master lines of Figure 6 (d): in the horizontal plane through `centre`, lines along x
/// at offsets in y and lines along y at offsets in x, each offset a fraction of the hull's
/// reach from the centre in that direction, each line clipped to the hull.
struct MasterLines {
  Eigen::MatrixX3d points;       ///< #lines * kLinePoints by 3, line after line
  std::vector<char> direction;   ///< 'x' or 'y' per line
  std::vector<double> offset;    ///< signed offset from the centre (metres)
  std::vector<double> fraction;  ///< offset over the reach on that side, within +-kLineReach
  std::vector<double> length;    ///< metres
};

MasterLines master_lines(const TriangleMesh& hull, const Eigen::Vector3d& centre) {
  const BoundaryRayCaster caster(hull);
  const double reach = (hull.V.colwise().maxCoeff() - hull.V.colwise().minCoeff()).norm();
  MasterLines L;
  std::vector<Eigen::Vector3d> pts;
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d along = axis == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d across = axis == 0 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    const auto exit = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& u) {
      const RayHit h = caster.cast(from, u, reach);
      if (!h.hit) throw ComputeError("fig6_contours: a line left no trace on the master hull");
      return h.point;
    };
    const double reach_plus = (exit(centre, across) - centre).norm();
    const double reach_minus = (exit(centre, -across) - centre).norm();
    for (int k = 0; k < kLineOffsets; ++k) {
      const double f = -kLineReach + 2 * kLineReach * k / (kLineOffsets - 1);
      const double offset = f >= 0 ? f * reach_plus : f * reach_minus;
      const Eigen::Vector3d p0 = centre + offset * across;
      const Eigen::Vector3d a = exit(p0, -along), b = exit(p0, along);
      const Eigen::Vector3d from = a + kLineEndInset * (b - a), to = b - kLineEndInset * (b - a);
      for (int j = 0; j < kLinePoints; ++j)
        pts.push_back(from + (to - from) * double(j) / (kLinePoints - 1));
      L.direction.push_back(axis == 0 ? 'x' : 'y');
      L.offset.push_back(offset);
      L.fraction.push_back(f);
      L.length.push_back((to - from).norm());
    }
  }
  L.points.resize(Eigen::Index(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) L.points.row(Eigen::Index(i)) = pts[i].transpose();
  return L;
}

/// Largest distance of a row of P from the chord joining its first and last rows, over the
/// chord's length.
double chord_deviation(const Eigen::MatrixX3d& P) {
  const Eigen::Vector3d a = P.row(0), b = P.row(P.rows() - 1);
  const double length = (b - a).norm();
  const Eigen::Vector3d u = (b - a) / length;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d d = P.row(i).transpose() - a;
    worst = std::max(worst, (d - d.dot(u) * u).norm());
  }
  return worst / length;
}

void run_fig6(const fs::path& out_dir) {
  const std::vector<Scenario> scenarios = {
      {"1: container -> mug", "1_container_to_mug", "container", "mug"},
      {"2: wrist -> pot", "2_wrist_to_pot", "wrist", "pot"},
      {"3: shoulder -> pot", "3_shoulder_to_pot", "shoulder", "pot", true}};
  const std::vector<Variant>& variant_list = figure_variants();
  const InverseOptions inverse_options;
  std::vector<std::unique_ptr<ExportFolder>> folders;  // outlive tx: see fig5_pipeline
  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "fig6.csv");
  const auto lines_csv_path = tx.stage(out_dir / "fig6_lines.csv");
  const auto md_path = tx.stage(out_dir / "fig6.md");
  // The contours: a row per scenario, height, loop and variant in both outputs.
  Table contours{{{"scenario", "scenario", false, true},
                  {"height_m", "height (mm)", true},
                  {"contour", "loop", false, true},
                  {"variant", ""},
                  {"preset", "preset"},
                  {"model", "model"},
                  {"points", ""},
                  {"converged", ""},
                  {"", "converged", true},
                  {"max_residual_m", "residual (m)", true},
                  {"max_iterations", "iter", true},
                  {"folded_points", ""},
                  {"stalled_points", ""},
                  {"g_folded_samples", ""},
                  {"g_folded_grid", ""},
                  {"", "g folds samples / grid"},
                  {"slave_contour_length_m", ""},
                  {"master_path_length_m", ""},
                  {"", "lengths slave / master (mm)"},
                  {"contour_inside_slave_boundary", "loop in slave boundary", true},
                  {"path_inside_master_boundary", ""},
                  {"path_max_outside_m", ""},
                  {"", "path in master boundary"},
                  {"", "inverse"}}};
  // The lines: the CSV has a row per scenario, line and variant; the Markdown has a table per
  // scenario with a row per line, the variants side by side in each cell (lines_table).
  Table lines_csv{{{"scenario", "", false, true},
                   {"direction", ""},
                   {"offset_m", ""},
                   {"offset_fraction", ""},
                   {"length_m", ""},
                   {"variant", ""},
                   {"preset", ""},
                   {"model", ""},
                   {"deviation", ""},
                   {"middle_half_deviation", ""},
                   {"inside_master_boundary", ""}}};
  std::ostringstream md, lines_md;
  std::string variant_names;
  for (std::size_t p = 0; p < variant_list.size(); ++p)
    variant_names += (p ? (p + 1 == variant_list.size() ? " and `" : ", `") : "`") +
                     variant_list[p].name() + "`";
  md << "Figure 6 without a user: horizontal loops of " << kContourPoints << " points at "
     << kHeights << " heights (from 1/" << kHeights + 1 << " to " << kHeights << "/" << kHeights + 1
     << " of the object's height), pulled back through g by the inverse (`invert_path`, "
        "mapping/inverse.h: damped Newton, each point started from the previous solution, "
        "converged when |g(x) - y| <= "
     << format_sci(inverse_options.tolerance, 0)
     << " m) to the master path the patient would have to move, for every mapping model: the "
        "paper preset (its thin plate spline) and the recommended preset with each model ("
     << variant_names
     << "; every map kept where it folds, `allow_folds`). Two loops per height: *object wall*, "
        "at "
     << format_fixed(100 * kWallFraction, 0)
     << " % of the way from the object's axis to the wall of the slave truth (the contour the "
        "paper's user traced), and *slave boundary*, at the same fraction of the way to the "
        "variant's computed slave boundary (inside what g was fitted to reach: a demonstration "
        "does not reach every wall). Demonstrations simulated with `demo::simulate` (master "
        "seed "
     << kMasterSeed << ", slave seed " << kSlaveSeed
     << "), maps by `build_map`. *converged*: points solved, of the loop's points; *residual*: "
        "largest |g(x) - y| over all points; *iter*: most Newton iterations of one point; *g "
        "folds*: fraction of the kept master samples / of a grid inside the master boundary "
        "where det(dg/dx) <= 0 (MapQuality); *lengths*: of the slave loop and of the master "
        "path (mm); *loop in slave boundary*: fraction of the loop inside the computed slave "
        "boundary; *path in master boundary*: whether the whole master path lies inside the "
        "master boundary (else the fraction inside and the farthest it leaves it); *inverse*: "
        "how the inverse behaved where g folds (det dg/dx <= 0 at a solution: a mirrored "
        "branch; stalled: a local minimum of |g - y|, where the loop leaves the image of the "
        "branch the path is on). Where g folds a slave point can have several master preimages "
        "or none; a fold-free model has exactly one preimage for every point of its image.\n\n";

  for (const Scenario& sc : scenarios) {
    std::fprintf(stderr, "fig6_contours: %s\n", sc.label.c_str());
    const fs::path dir = out_dir / sc.folder;
    folders.push_back(std::make_unique<ExportFolder>(dir));
    const Eigen::MatrixX3d demo_m = demonstration(sc.master, kMasterSeed);
    const Eigen::MatrixX3d demo_s = demonstration(sc.slave, kSlaveSeed);
    const TriangleMesh truth = demo::scenario_truth(sc.slave);
    const ContourFrame frame = contour_frame(truth);
    const Eigen::MatrixX3d wall = contours_inside(truth, frame, "the object's wall");
    stage_line_set(tx, dir / "wall_contours.ply", wall, loop_edges(kHeights, kContourPoints, {}));

    std::vector<MapResult> maps;
    for (const Variant& v : variant_list) maps.push_back(build_map(demo_m, demo_s, v.options()));

    // Per variant and family: the slave loops and their master paths, height after height.
    struct Family {
      std::string label;
      Eigen::MatrixX3d Y;              // kHeights * kContourPoints by 3
      std::vector<InversePath> paths;  // kHeights
    };
    std::vector<std::vector<Family>> families(variant_list.size());
    for (std::size_t p = 0; p < variant_list.size(); ++p) {
      const MapResult& m = maps[p];
      const fs::path pdir = dir / variant_list[p].name();
      folders.push_back(std::make_unique<ExportFolder>(pdir));
      const Eigen::MatrixX3d recorded =
          contours_inside(m.slave_boundary.mesh, frame, "the slave boundary");
      stage_line_set(tx, pdir / "boundary_contours.ply", recorded,
                     loop_edges(kHeights, kContourPoints, {}));
      families[p] = {{"object wall", wall, {}}, {"slave boundary", recorded, {}}};
      for (Family& fam : families[p]) {
        Eigen::MatrixX3d X(fam.Y.rows(), 3);
        std::vector<bool> converged;
        for (int h = 0; h < kHeights; ++h) {
          const Eigen::MatrixX3d Y = fam.Y.middleRows(h * kContourPoints, kContourPoints);
          fam.paths.push_back(
              invert_path(m.mapping, Y, inverse_start(m.mapping, Y.row(0).transpose())));
          X.middleRows(h * kContourPoints, kContourPoints) = fam.paths.back().X;
          for (const InverseResult& r : fam.paths.back().points) converged.push_back(r.converged);
        }
        const std::string file =
            fam.label == "object wall" ? "master_paths_wall.ply" : "master_paths_boundary.ply";
        stage_line_set(tx, pdir / file, X, loop_edges(kHeights, kContourPoints, converged));
      }
    }

    for (int h = 0; h < kHeights; ++h) {
      const double z = frame.heights[std::size_t(h)];
      for (std::size_t f = 0; f < 2; ++f) {
        for (std::size_t p = 0; p < variant_list.size(); ++p) {
          const MapResult& m = maps[p];
          const Family& fam = families[p][f];
          const Eigen::MatrixX3d Y = fam.Y.middleRows(h * kContourPoints, kContourPoints);
          const InversePath& path = fam.paths[std::size_t(h)];
          const BoundaryClamp master(m.master_boundary.mesh), slave(m.slave_boundary.mesh);
          Eigen::Index in_master = 0, in_slave = 0, stalled = 0;
          double outside = 0.0;
          for (Eigen::Index i = 0; i < Y.rows(); ++i) {
            const double d = master.signed_distance(path.X.row(i).transpose());
            in_master += d <= 0.0;
            outside = std::max(outside, d);
            in_slave += slave.contains(Y.row(i).transpose());
            stalled += path.points[std::size_t(i)].status == InverseStatus::Stalled;
          }
          const double n = double(Y.rows());
          const double slave_length = loop_length(Y), master_length = loop_length(path.X);
          const std::string preset = preset_name(variant_list[p].preset);
          const std::string model = map_model_name(variant_list[p].model);
          const MapQuality& q = m.report.quality;
          const std::string inside_text = in_master == Y.rows()
                                              ? "yes"
                                              : "no: " + format_percent(double(in_master) / n) +
                                                    " in, up to " +
                                                    format_fixed(1000 * outside, 1) + " mm out";
          add_row(contours, {sc.label,
                             Cell(z, format_fixed(1000 * z, 1)),
                             fam.label,
                             variant_list[p].name(),
                             preset,
                             model,
                             Y.rows(),
                             path.converged,
                             std::to_string(path.converged) + " / " + std::to_string(Y.rows()),
                             Cell(path.max_residual, format_sci(path.max_residual)),
                             path.max_iterations,
                             path.folded,
                             stalled,
                             q.samples.fraction,
                             q.grid.fraction,
                             percent(q.samples.fraction) + " / " + percent(q.grid.fraction),
                             slave_length,
                             master_length,
                             format_fixed(1000 * slave_length, 0) + " / " +
                                 format_fixed(1000 * master_length, 0),
                             Cell(in_slave / n, format_fixed(100 * in_slave / n, 1) + " %"),
                             in_master / n,
                             outside,
                             inside_text,
                             Cell(fold_behaviour(path), markdown_escape(fold_behaviour(path)))});
        }
      }
    }

    if (!sc.lines) continue;
    // The master lines: through the convex hull of the raw master demonstration (the same
    // lines for every variant), in the horizontal plane through its centroid.
    BoundaryOptions hull_options;
    hull_options.method = BoundaryMethod::Convex;
    const TriangleMesh hull = compute_boundary(demo_m, hull_options).mesh;
    const Eigen::Vector3d centre = volume_centroid(hull);
    const MasterLines L = master_lines(hull, centre);
    const Eigen::Index lines = Eigen::Index(L.length.size());
    stage_line_set(tx, dir / "master_lines.ply", L.points, line_edges(lines, kLinePoints));
    // Per variant and line: deviation of the whole line, of its middle half, and the fraction of
    // the line inside the variant's master boundary.
    const Eigen::Index quarter = kLinePoints / 4, half = kLinePoints - 2 * quarter;
    std::vector<std::vector<double>> deviation(variant_list.size()), middle(variant_list.size()),
        inside_fraction(variant_list.size());
    for (std::size_t p = 0; p < variant_list.size(); ++p) {
      const MapResult& m = maps[p];
      const Eigen::MatrixX3d mapped = m.mapping.evaluate(L.points);
      stage_line_set(tx, dir / variant_list[p].name() / "mapped_lines.ply", mapped,
                     line_edges(lines, kLinePoints));
      const BoundaryClamp master(m.master_boundary.mesh);
      for (Eigen::Index l = 0; l < lines; ++l) {
        const Eigen::MatrixX3d line = mapped.middleRows(l * kLinePoints, kLinePoints);
        deviation[p].push_back(chord_deviation(line));
        middle[p].push_back(chord_deviation(line.middleRows(quarter, half)));
        Eigen::Index in = 0;
        for (Eigen::Index j = 0; j < kLinePoints; ++j)
          in += master.contains(L.points.row(l * kLinePoints + j).transpose());
        inside_fraction[p].push_back(double(in) / kLinePoints);
      }
    }
    lines_md << "\nStraight master lines through g (Figure 6 (d), " << sc.label
             << "): in the horizontal plane through the centroid of the convex hull of the master "
                "demonstration, "
             << kLineOffsets << " lines along x and " << kLineOffsets
             << " along y, offset from the centroid by -" << format_fixed(kLineReach, 1) << " .. "
             << format_fixed(kLineReach, 1)
             << " of the hull's reach on that side (*offset*: signed, mm, and as that fraction of "
                "the reach), each clipped to the hull less "
             << format_fixed(100 * kLineEndInset, 0) << " % at each end and sampled at "
             << kLinePoints
             << " points; the same lines for every variant. *deviation*: largest distance of "
                "g(line) from the chord joining its mapped ends, over the chord's length (0 for "
                "a line that stays straight); *middle half*: the same for the middle half of the "
                "line alone (its ends are on the boundary); *in boundary*: fraction of the line "
                "inside that variant's master boundary (outside it g extrapolates). Each cell "
                "lists the variants in the order "
             << variant_names << ".\n\n";
    Table lines_table{{{"", "line"},
                       {"", "offset (mm)", true},
                       {"", "offset / reach", true},
                       {"", "length (mm)", true},
                       {"", "deviation"},
                       {"", "middle half"},
                       {"", "in boundary"}}};
    const auto cells = [&](const std::vector<std::vector<double>>& v, std::size_t i, int digits) {
      std::string c;
      for (std::size_t p = 0; p < v.size(); ++p)
        c += (p ? " / " : "") + format_fixed(100 * v[p][i], digits) + " %";
      return c;
    };
    for (Eigen::Index l = 0; l < lines; ++l) {
      const std::size_t i = std::size_t(l);
      for (std::size_t p = 0; p < variant_list.size(); ++p) {
        add_row(lines_csv,
                {sc.label, std::string(1, L.direction[i]), L.offset[i], L.fraction[i], L.length[i],
                 variant_list[p].name(), preset_name(variant_list[p].preset),
                 map_model_name(variant_list[p].model), deviation[p][i], middle[p][i],
                 inside_fraction[p][i]});
      }
      add_row(lines_table,
              {"along " + std::string(1, L.direction[i]), format_fixed(1000 * L.offset[i], 1),
               format_fixed(L.fraction[i], 1), format_fixed(1000 * L.length[i], 1),
               cells(deviation, i, 2), cells(middle, i, 2), cells(inside_fraction, i, 0)});
    }
    lines_md << markdown_text(lines_table);
    // The paper's claim as numbers: central lines against the outer ones.
    lines_md << "\nMean over the lines with |offset / reach| <= " << format_fixed(kInnerLines, 1)
             << " against those with >= " << format_fixed(kOuterLines, 1)
             << ", of the deviation and of the middle half's:";
    for (std::size_t p = 0; p < variant_list.size(); ++p) {
      double inner = 0.0, outer = 0.0, inner_mid = 0.0, outer_mid = 0.0;
      int n_inner = 0, n_outer = 0;
      for (std::size_t i = 0; i < L.fraction.size(); ++i) {
        const double f = std::abs(L.fraction[i]);
        if (f <= kInnerLines + 1e-9) {
          inner += deviation[p][i];
          inner_mid += middle[p][i];
          ++n_inner;
        }
        if (f >= kOuterLines - 1e-9) {
          outer += deviation[p][i];
          outer_mid += middle[p][i];
          ++n_outer;
        }
      }
      lines_md << (p ? "; " : " ") << "`" << variant_list[p].name() << "` "
               << format_fixed(100 * inner / n_inner, 2) << " % against "
               << format_fixed(100 * outer / n_outer, 2) << " % (middle half "
               << format_fixed(100 * inner_mid / n_inner, 2) << " % against "
               << format_fixed(100 * outer_mid / n_outer, 2) << " %)";
    }
    lines_md << ".\n";
  }
  md << markdown_text(contours) << lines_md.str();
  md << "\nFiles (PLY line sets): per scenario folder `wall_contours.ply`, per variant folder "
        "(<preset>_<model>: "
     << variant_names
     << ") "
        "`boundary_contours.ply` (the loops), `master_paths_wall.ply` and "
        "`master_paths_boundary.ply` (their master paths; a segment is left out where an end did "
        "not converge); scenario 3 also `master_lines.ply` and per variant `mapped_lines.ply`.\n";
  write_text_file(csv_path, csv_text(contours));
  write_text_file(lines_csv_path, csv_text(lines_csv));
  write_text_file(md_path, md.str());
  tx.commit();
  for (auto& f : folders) f->keep();
}

const ExperimentRegistration registration{
    {"fig6_contours",
     "Figure 6: object contours pulled back through the inverse of g, and straight master lines "
     "mapped forward (scenario 3), per preset and mapping model",
     &run_fig6}};

}  // namespace
}  // namespace workspan::experiments

// SPDX-License-Identifier: GPL-3.0-or-later
// tab_boundaries: the four boundary methods on one C-shaped workspace with a known truth.
//
// The workspace is the analytic C-shape of tests/support/shapes.h (a 270 degree ring sector, radii
// 0.06 .. 0.12 m, height 0.15 m, exact volume 3/4 pi (R^2 - r^2) h): the shape a flexed,
// spastic elbow leaves (paper section I), with an exact volume and a truth mesh. It gets as
// many samples as a 45 s demonstration at 1 kHz, drawn uniformly in the volume: a
// demonstration that covered the whole range, so the table measures the methods and not
// how well someone swept the space. Each method's volume, volume error, symmetric Hausdorff
// distance and volume IoU against the truth, the fraction of samples it encloses and its time go
// into tab_boundaries.csv/.md; every boundary mesh is written as PLY beside them.
#include <chrono>
#include <numbers>
#include <sstream>

#include "boundary/boundary.h"
#include "boundary/iou.h"
#include "common/format.h"
#include "common/output.h"
#include "experiments/experiment.h"
#include "experiments/table.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"

namespace workspan::experiments {
namespace {

struct Row {
  std::string label;
  std::string parameters;
  BoundaryOptions options;
};

void run_tab_boundaries(const std::filesystem::path& out_dir) {
  constexpr TestShape shape = TestShape::CShape;
  constexpr int samples = 45000;  // 45 s at 1 kHz
  const Eigen::MatrixX3d P = sample_shape(shape, samples, 2026);
  const TriangleMesh truth = shape_mesh(shape, 512);
  const double true_volume = shape_volume(shape);

  std::vector<Row> rows;
  const auto add = [&](const std::string& label, BoundaryMethod m, auto&& tweak) {
    Row r{label, "", {}};
    r.options.method = m;
    tweak(r.options);
    rows.push_back(r);
  };
  add("slices (z)", BoundaryMethod::Slices, [](BoundaryOptions&) {});
  add("slices (x)", BoundaryMethod::Slices, [](BoundaryOptions& o) { o.axis = SliceAxis::X; });
  add("convex (Qhull)", BoundaryMethod::Convex, [](BoundaryOptions&) {});
  add("convex (CGAL)", BoundaryMethod::Convex,
      [](BoundaryOptions& o) { o.hull = HullEngine::Cgal; });
  add("alpha-shape", BoundaryMethod::AlphaShape, [](BoundaryOptions&) {});
  add("alpha-wrap", BoundaryMethod::AlphaWrap, [](BoundaryOptions&) {});

  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "tab_boundaries.csv");
  const auto md_path = tx.stage(out_dir / "tab_boundaries.md");
  const auto truth_path = tx.stage(out_dir / "truth.ply");
  write_mesh_ply(truth_path, truth);

  // The CSV's method column is the row's number (listed under the table).
  Table table{{{"method", "method"},
               {"", "parameters"},
               {"volume_m3", "volume (cm^3)", true},
               {"volume_error", "volume error", true},
               {"hausdorff_m", "Hausdorff (mm)", true},
               {"iou", "IoU", true},
               {"iou_exact", ""},
               {"fraction_inside", "samples inside", true},
               {"seconds", "time (ms)", true},
               {"vertices", ""},
               {"faces", ""}}};
  std::ostringstream md;
  md << "Boundaries of a C-shaped workspace (analytic 270-degree ring sector, radii 0.06-0.12 m, "
        "height 0.15 m, true volume "
     << format_fixed(true_volume * 1e6, 1) << " cm^3), " << samples
     << " samples (as many as 45 s at 1 kHz) uniform in the volume (seed 2026). Errors against the "
        "exact "
        "shape; Hausdorff distance is symmetric (vertices + 20000 area samples per mesh); IoU by "
        "corefinement, or a 96-column ray grid where corefinement is impossible.\n\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const Boundary b = compute_boundary(P, r.options);
    const double v = volume(b.mesh);
    const double err = (v - true_volume) / true_volume;
    const double h = hausdorff_distance(b.mesh, truth);
    const IouResult iou = volume_iou(b.mesh, truth, IouOptions{});
    const double in = fraction_inside(b.mesh, P);
    std::string params;
    switch (b.method) {
      case BoundaryMethod::Slices:
        params = "H = " + format_fixed(b.slice_thickness * 1000.0, 2) + " mm, " +
                 std::to_string(b.bands) + " bands, " + std::to_string(b.skipped.size()) +
                 " skipped";
        break;
      case BoundaryMethod::Convex:
        params = hull_engine_name(b.hull);
        break;
      case BoundaryMethod::AlphaShape:
        params = "alpha = " + format_fixed(b.alpha * 1e6, 1) + " mm^2 (" +
                 format_fixed(b.alpha / b.optimal_alpha, 1) + " x optimal)";
        break;
      case BoundaryMethod::AlphaWrap:
        params = "alpha = " + format_fixed(b.alpha * 1000.0, 1) +
                 " mm, offset = " + format_fixed(b.offset * 1000.0, 2) + " mm";
        break;
    }
    add_row(
        table,
        {Cell(k, r.label), params, Cell(v, format_fixed(v * 1e6, 1)),
         Cell(err, (err >= 0 ? "+" : "") + format_fixed(err * 100.0, 1) + " %"),
         Cell(h, format_fixed(h * 1000.0, 1)),
         Cell(iou.iou, format_fixed(iou.iou, 3) + (iou.used == IouMethod::Grid ? " (grid)" : "")),
         iou.used == IouMethod::Corefine ? 1.0 : 0.0, Cell(in, format_fixed(in * 100.0, 1) + " %"),
         Cell(b.seconds, format_fixed(b.seconds * 1000.0, 1)), b.mesh.V.rows(), b.mesh.F.rows()});
    std::string file = r.label;
    for (char& c : file) {
      if (c == ' ') c = '_';
    }
    std::erase_if(file, [](char c) { return c == '(' || c == ')'; });
    write_mesh_ply(tx.stage(out_dir / (file + ".ply")), b.mesh);
  }
  md << markdown_text(table) << "\nRow order in tab_boundaries.csv (column `method`): ";
  for (std::size_t k = 0; k < rows.size(); ++k)
    md << k << " = " << rows[k].label << (k + 1 < rows.size() ? ", " : ".\n");
  write_text_file(csv_path, csv_text(table));
  write_text_file(md_path, md.str());
  tx.commit();
}

const ExperimentRegistration registration{
    {"tab_boundaries",
     "boundary methods on a C-shaped workspace: volume, Hausdorff and IoU against the truth",
     &run_tab_boundaries}};

}  // namespace
}  // namespace workspan::experiments

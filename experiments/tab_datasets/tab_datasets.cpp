// SPDX-License-Identifier: GPL-3.0-or-later
// tab_datasets: the shipped datasets (datasets/README.md) regenerated in memory with the same
// options as scripts/make-datasets.sh, and described: samples, bounding box, truth volume,
// convex-hull volume over truth volume (how far from convex the region is), and the share of
// the truth's volume the demonstration's own convex hull covers.
#include <string>

#include "boundary/boundary.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "experiments/experiment.h"
#include "experiments/table.h"
#include "mesh/exact/measures.h"

namespace workspan::experiments {
namespace {

struct Dataset {
  const char* file;
  const char* scenario;
  std::uint64_t seed;
  double outliers;
};

// Keep in step with scripts/make-datasets.sh (the test that regenerates a dataset checks
// one of them byte for byte).
constexpr Dataset kDatasets[] = {
    {"container_demo.csv", "container", 101, 0.0},
    {"mug_demo.csv", "mug", 102, 0.0},
    {"wrist_demo.csv", "wrist", 201, 0.0},
    {"pot_demo.csv", "pot", 202, 0.0},
    {"shoulder_demo.csv", "shoulder", 301, 0.0},
    {"hypertonic_demo.csv", "hypertonic", 401, 0.0},
    {"sphere_demo.csv", "sphere", 501, 0.0},
    {"container_outliers_demo.csv", "container", 601, 0.01},
};

void run(const std::filesystem::path& out_dir) {
  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "datasets.csv");
  const auto md_path = tx.stage(out_dir / "datasets.md");
  // The CSV holds numbers only: its first column is the row of kDatasets, the bounds are a
  // column each (metres); the Markdown table names the file and gives each range in mm.
  Table table{{{"dataset", "dataset"},
               {"", "scenario"},
               {"", "seed"},
               {"samples", "samples"},
               {"outliers", "outliers"},
               {"xmin", ""},
               {"xmax", ""},
               {"", "x range (mm)"},
               {"ymin", ""},
               {"ymax", ""},
               {"", "y range (mm)"},
               {"zmin", ""},
               {"zmax", ""},
               {"", "z range (mm)"},
               {"truth_volume_l", "truth volume (l)"},
               {"", "truth method"},
               {"truth_hull_ratio", "hull / truth"},
               {"demo_hull_share", "demo hull / truth"}}};
  const auto mm_range = [](double lo, double hi) {
    return format_fixed(lo * 1e3, 1) + " .. " + format_fixed(hi * 1e3, 1);
  };
  Eigen::Index row = 0;
  for (const Dataset& d : kDatasets) {
    demo::SimulationOptions o;
    o.scenario = d.scenario;
    o.seed = d.seed;
    o.rate = 100.0;
    o.outliers = d.outliers;
    const demo::Demonstration demo = demo::simulate(o);
    demo::TruthReport truth;
    const TriangleMesh truth_mesh = demo::scenario_truth(d.scenario, o, &truth);
    const double truth_hull = volume(convex_hull(truth_mesh.V));
    // The demonstration's hull, outliers left out (they are labelled).
    std::vector<Eigen::Index> keep;
    for (Eigen::Index k = 0; k < demo.positions.rows(); ++k) {
      if (!demo.outlier[static_cast<std::size_t>(k)]) keep.push_back(k);
    }
    Eigen::MatrixX3d clean(static_cast<Eigen::Index>(keep.size()), 3);
    for (std::size_t k = 0; k < keep.size(); ++k)
      clean.row(static_cast<Eigen::Index>(k)) = demo.positions.row(keep[k]);
    const double demo_hull = volume(convex_hull(clean));
    const Eigen::RowVector3d lo = demo.positions.colwise().minCoeff();
    const Eigen::RowVector3d hi = demo.positions.colwise().maxCoeff();
    const auto outliers =
        static_cast<double>(demo.positions.rows()) - static_cast<double>(keep.size());
    std::string method = truth.method;
    if (truth.alpha > 0.0) {
      method += " (" + std::to_string(truth.joint_samples) + " postures, alpha " +
                format_fixed(truth.alpha * 1e3, 1) + " mm, offset " +
                format_fixed(truth.offset * 1e3, 2) + " mm)";
    }
    add_row(table,
            {Cell(row, d.file), d.scenario, d.seed, demo.positions.rows(),
             Cell(outliers, format_g(outliers, 6)), lo.x(), hi.x(), mm_range(lo.x(), hi.x()),
             lo.y(), hi.y(), mm_range(lo.y(), hi.y()), lo.z(), hi.z(), mm_range(lo.z(), hi.z()),
             Cell(truth.volume * 1e3, format_fixed(truth.volume * 1e3, 3)), method,
             Cell(truth_hull / truth.volume, format_fixed(truth_hull / truth.volume, 3)),
             Cell(demo_hull / truth.volume, format_fixed(demo_hull / truth.volume, 3))});
    ++row;
  }
  write_text_file(csv_path, csv_text(table));
  write_text_file(md_path, markdown_text(table));
  tx.commit();
}

const ExperimentRegistration registration{
    {"tab_datasets", "the shipped datasets: samples, bounds, truth volumes, non-convexity", &run}};

}  // namespace
}  // namespace workspan::experiments

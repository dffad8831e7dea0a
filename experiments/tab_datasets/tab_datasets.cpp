// SPDX-License-Identifier: GPL-3.0-or-later
// tab_datasets: the shipped datasets (datasets/README.md) regenerated in memory with the same
// options as scripts/make-datasets.sh, and described: samples, bounding box, truth volume,
// convex-hull volume over truth volume (how far from convex the region is), and the share of
// the truth's volume the demonstration's own convex hull covers.
#include <sstream>

#include "boundary/boundary.h"
#include "boundary/measures.h"
#include "common/csv.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "experiments/experiment.h"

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
  std::vector<std::string> columns = {
      "samples",        "outliers", "xmin", "xmax",           "ymin",
      "ymax",           "zmin",     "zmax", "truth_volume_l", "truth_hull_ratio",
      "demo_hull_share"};
  Eigen::MatrixXd table(std::size(kDatasets), static_cast<Eigen::Index>(columns.size()));
  std::ostringstream md;
  md << "| dataset | scenario | seed | samples | outliers | x range (mm) | y range (mm) | z range "
        "(mm) "
        "| truth volume (l) | truth method | hull / truth | demo hull / truth |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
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
    table.row(row) << static_cast<double>(demo.positions.rows()), outliers, lo.x(), hi.x(), lo.y(),
        hi.y(), lo.z(), hi.z(), truth.volume * 1e3, truth_hull / truth.volume,
        demo_hull / truth.volume;
    md << "| " << d.file << " | " << d.scenario << " | " << d.seed << " | " << demo.positions.rows()
       << " | " << outliers << " | " << format_fixed(lo.x() * 1e3, 1) << " .. "
       << format_fixed(hi.x() * 1e3, 1) << " | " << format_fixed(lo.y() * 1e3, 1) << " .. "
       << format_fixed(hi.y() * 1e3, 1) << " | " << format_fixed(lo.z() * 1e3, 1) << " .. "
       << format_fixed(hi.z() * 1e3, 1) << " | " << format_fixed(truth.volume * 1e3, 3) << " | "
       << truth.method;
    if (truth.alpha > 0.0) {
      md << " (" << truth.joint_samples << " postures, alpha " << format_fixed(truth.alpha * 1e3, 1)
         << " mm, offset " << format_fixed(truth.offset * 1e3, 2) << " mm)";
    }
    md << " | " << format_fixed(truth_hull / truth.volume, 3) << " | "
       << format_fixed(demo_hull / truth.volume, 3) << " |\n";
    ++row;
  }
  std::vector<std::string> named = {"dataset"};
  named.insert(named.end(), columns.begin(), columns.end());
  // The CSV holds numbers only; its first column is the row of kDatasets.
  Eigen::MatrixXd numbered(table.rows(), table.cols() + 1);
  for (Eigen::Index i = 0; i < table.rows(); ++i) numbered(i, 0) = static_cast<double>(i);
  numbered.rightCols(table.cols()) = table;
  write_csv(csv_path, named, numbered);
  write_text_file(md_path, md.str());
  tx.commit();
}

const ExperimentRegistration registration{
    {"tab_datasets", "the shipped datasets: samples, bounds, truth volumes, non-convexity", &run}};

}  // namespace
}  // namespace workspan::experiments

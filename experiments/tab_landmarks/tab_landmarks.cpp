// SPDX-License-Identifier: GPL-3.0-or-later
// tab_landmarks: the landmark methods on the paper's three scenarios (section IV).
//
// Scenario 1: container (master) -> mug (slave); 2: wrist-only workspace -> pot;
// 3: shoulder-only workspace -> pot. Each demonstration is simulated (demo/simulate.h, 45 s
// at 1 kHz, fixed seeds), its boundary computed two ways -- the convex hull C of eq. 9 and
// the paper's slice-wise approximation of it -- and each landmark method run on the pair of
// boundaries: paper-rays with our default constants, paper-rays with c = 0 for both angles
// (eq. 11 read with no offset), Fibonacci rays and angle-matched vertices, all with 100
// directions. The spline through the pairs is fitted with the paper's kernel (fit_tps);
// its bending energy (sum of w^T K w over x, y, z) and condition estimate go into
// tab_landmarks.csv/.md with the ray statistics.
#include <chrono>
#include <numbers>
#include <sstream>

#include "boundary/boundary.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "experiments/experiment.h"
#include "experiments/table.h"
#include "landmarks/landmarks.h"
#include "tps/spline.h"

namespace workspan::experiments {
namespace {

struct Scenario {
  std::string label;
  std::string master;
  std::string slave;
};

struct Method {
  std::string label;
  LandmarkOptions options;
};

Eigen::MatrixX3d demonstration(const std::string& scenario, std::uint64_t seed) {
  demo::SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  return demo::simulate(o).positions;
}

void run_tab_landmarks(const std::filesystem::path& out_dir) {
  const std::vector<Scenario> scenarios = {{"1: container -> mug", "container", "mug"},
                                           {"2: wrist -> pot", "wrist", "pot"},
                                           {"3: shoulder -> pot", "shoulder", "pot"}};
  std::vector<Method> methods;
  {
    Method paper{"paper-rays d=10 (c=0.1, 0.2)", {}};
    methods.push_back(paper);
    Method zero{"paper-rays d=10 (c=0, 0)", {}};
    zero.options.paper.c_theta = 0.0;
    zero.options.paper.c_phi = 0.0;
    methods.push_back(zero);
    Method fib{"fibonacci N=100", {}};
    fib.options.method = LandmarkMethod::Fibonacci;
    methods.push_back(fib);
    Method angle{"angle-matched N=100", {}};
    angle.options.method = LandmarkMethod::AngleMatched;
    methods.push_back(angle);
  }
  const std::vector<std::pair<std::string, BoundaryMethod>> boundaries = {
      {"convex", BoundaryMethod::Convex}, {"slices", BoundaryMethod::Slices}};

  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "tab_landmarks.csv");
  const auto md_path = tx.stage(out_dir / "tab_landmarks.md");
  Table table{{{"scenario", "scenario", false, true},
               {"boundary", "boundary"},
               {"method", "method", false, true},
               {"rays", ""},
               {"pairs", "pairs", true},
               {"merged", "merged", true},
               {"repeats", "repeats", true},
               {"min_separation_deg", "min sep (deg)", true},
               {"misses", "misses", true},
               {"multiple_crossings", "multi", true},
               {"origin_moved", "moved"},
               {"bending_energy", "bending energy", true},
               {"condition", "condition", true},
               {"sweeps", "sweeps", true},
               {"seconds", ""}}};
  std::ostringstream md;
  md << "Landmark methods on the paper's three scenarios. Demonstrations simulated with "
        "`demo::simulate` (45 s at 1 kHz; master seed 1, slave seed 2); boundaries by "
        "`compute_boundary` (convex: the hull C of eq. 9; slices: the paper's slice-wise "
        "approximation, automatic band thickness). Every method casts or seeds 100 "
        "directions. *merged*: pairs dropped because their landmark coincided with an earlier "
        "one (for angle-matched: seeds whose nearest vertex was taken); *repeats*: rays within "
        "1e-6 rad of an earlier ray; *min sep*: smallest angle between two rays (angle-matched: "
        "between the directions of its final master landmarks); *misses*: rays that crossed "
        "no boundary, master + slave; *multi*: rays crossing a boundary more than once "
        "(master + slave; the outermost crossing is kept); *moved*: the median lay outside "
        "the boundary and the rays started from an interior point (m: master, s: slave). "
        "Energy: bending energy of the paper-kernel spline through the pairs (sum over x, y, "
        "z of w^T K w, original units); condition: its 1-norm condition estimate; sweeps: "
        "angle-matched improvement sweeps.\n\n";

  for (const Scenario& sc : scenarios) {
    const Eigen::MatrixX3d demo_m = demonstration(sc.master, 1);
    const Eigen::MatrixX3d demo_s = demonstration(sc.slave, 2);
    for (const auto& [bname, bmethod] : boundaries) {
      BoundaryOptions bo;
      bo.method = bmethod;
      const TriangleMesh bm = compute_boundary(demo_m, bo).mesh;
      const TriangleMesh bs = compute_boundary(demo_s, bo).mesh;
      for (const Method& me : methods) {
        const auto start = std::chrono::steady_clock::now();
        const LandmarkPairs p = compute_landmarks(bm, bs, me.options);
        const ThinPlateSpline g = fit_tps(p.master, p.slave);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const LandmarkReport& r = p.report;
        const auto misses = r.master.misses.size() + r.slave.misses.size();
        const auto multi = r.master.multiple_crossings.size() + r.slave.multiple_crossings.size();
        const std::string moved =
            std::string(r.master.origin_moved ? "m" : "") + (r.slave.origin_moved ? "s" : "");
        const double min_sep_deg = r.ray_set.min_separation * 180.0 / std::numbers::pi;
        const int sweeps = r.energies.empty() ? 0 : static_cast<int>(r.energies.size()) - 1;
        add_row(table, {sc.label, bname, me.label, r.rays, p.master.rows(), r.merged,
                        r.ray_set.repeats, Cell(min_sep_deg, format_fixed(min_sep_deg, 2)), misses,
                        multi, moved.empty() ? "-" : moved,
                        Cell(g.bending_energy(), format_sci(g.bending_energy(), 3)),
                        Cell(g.condition_estimate(), format_sci(g.condition_estimate(), 3)), sweeps,
                        seconds});
      }
    }
  }
  md << markdown_text(table);
  write_text_file(csv_path, csv_text(table));
  write_text_file(md_path, md.str());
  tx.commit();
}

const ExperimentRegistration registration{
    {"tab_landmarks",
     "landmark methods (paper rays, Fibonacci, angle-matched) on the paper's three scenarios",
     &run_tab_landmarks}};

}  // namespace
}  // namespace workspan::experiments

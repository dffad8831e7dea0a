// SPDX-License-Identifier: GPL-3.0-or-later
// Figure 2 of the paper: a unit sphere with six landmarks at (0,0,+-1), (0,+-1,0), (+-1,0,0);
// the top landmark moves to (0,0,0) and, in a second case, to (0,0,3), the other five stay.
// Writes the deformed sphere surfaces, the deformed interior points of the cross-section
// y = 0, and a table of landmark residuals and bending energies, for the paper's kernel and
// the biharmonic one.
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "common/format.h"
#include "common/output.h"
#include "experiments/experiment.h"
#include "experiments/table.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "mesh/mesh.h"
#include "mesh/primitives.h"
#include "tps/spline.h"

namespace workspan::experiments {
namespace {

// Enclosed volume of a closed, outward-oriented mesh (divergence theorem). Not the library's
// volume() (mesh/check.h), which sums about a corner of the bounding box: on these spheres it
// differs in the last one or two digits (2.0898694739973185 -> 2.089869473997316), and the
// figure's CSV and Markdown keep every digit.
double enclosed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

// The interior points of the cross-section y = 0: a square grid clipped to the unit disc.
Eigen::MatrixX3d cross_section(double spacing) {
  std::vector<Eigen::Vector3d> P;
  const int k = int(std::floor(1.0 / spacing));
  for (int i = -k; i <= k; ++i)
    for (int j = -k; j <= k; ++j) {
      const double x = i * spacing, z = j * spacing;
      if (x * x + z * z < 1.0) P.emplace_back(x, 0.0, z);
    }
  Eigen::MatrixX3d M(Eigen::Index(P.size()), 3);
  for (std::size_t i = 0; i < P.size(); ++i) M.row(Eigen::Index(i)) = P[i].transpose();
  return M;
}

void run(const std::filesystem::path& out_dir) {
  Eigen::MatrixX3d S(6, 3);
  S << 0, 0, 1, 0, 0, -1, 0, 1, 0, 0, -1, 0, 1, 0, 0, -1, 0, 0;
  const TriangleMesh sphere = icosphere_mesh(1.0, 4);
  const Eigen::MatrixX3d section = cross_section(0.05);

  OutputTransaction tx;
  // The CSV's kernel column is a number: 0 = paper, 1 = biharmonic (said under the table).
  Table table{{{"kernel", "kernel"},
               {"top_z", "top_z"},
               {"max_landmark_residual", "max landmark residual"},
               {"bending_energy", "bending energy"},
               {"volume", "volume"},
               {"top_of_surface", "top of surface"},
               {"centre_z", "g(0,0,0).z"}}};
  const auto g6 = [](double v) { return Cell(v, format_g(v, 6)); };
  const auto sphere_path = tx.stage(out_dir / "sphere.ply");
  write_mesh_ply(sphere_path, sphere);
  const auto section_path = tx.stage(out_dir / "section_y0.ply");
  write_point_file(section_path, PointSet{section, {}, {}});
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    for (double top : {0.0, 3.0}) {
      Eigen::MatrixX3d T = S;
      T(0, 2) = top;
      const ThinPlateSpline g = fit_tps(S, T, FitOptions{k});
      const std::string tag =
          std::string(kernel_name(k)) + (top == 0.0 ? "_top_to_0" : "_top_to_3");
      TriangleMesh deformed{g.evaluate(sphere.V), sphere.F};
      write_mesh_ply(tx.stage(out_dir / ("sphere_" + tag + ".ply")), deformed);
      write_point_file(tx.stage(out_dir / ("section_y0_" + tag + ".ply")),
                       PointSet{g.evaluate(section), {}, {}});
      const double residual = g.landmark_residuals().rowwise().norm().maxCoeff();
      add_row(table, {Cell(k == Kernel::Paper ? 0.0 : 1.0, kernel_name(k)), g6(top),
                      Cell(residual, format_sci(residual, 2)), g6(g.bending_energy()),
                      g6(enclosed_volume(deformed)), g6(deformed.V.col(2).maxCoeff()),
                      g6(g(Eigen::Vector3d::Zero()).z())});
    }
  }
  std::ostringstream md;
  md << "# Figure 2: a unit sphere deformed by moving its top landmark\n\n"
     << "Six landmarks at (0,0,+-1), (0,+-1,0), (+-1,0,0); the top one, (0,0,1), moves to\n"
     << "(0,0,top_z), the other five stay. Icosphere with " << sphere.V.rows() << " vertices "
     << "(undeformed volume " << format_double(enclosed_volume(sphere)) << "), " << section.rows()
     << " points on the cross-section y = 0.\n\n"
     << markdown_text(table)
     << "\nkernel column in fig2_sphere.csv: 0 = paper (r^2 ln r^2), 1 = biharmonic (r).\n";
  write_text_file(tx.stage(out_dir / "fig2_sphere.csv"), csv_text(table));
  write_text_file(tx.stage(out_dir / "fig2_sphere.md"), md.str());
  tx.commit();
}

const ExperimentRegistration registration{
    {"fig2_sphere", "Figure 2: unit sphere, top landmark to (0,0,0) and (0,0,3), both kernels",
     &run}};

}  // namespace
}  // namespace workspan::experiments

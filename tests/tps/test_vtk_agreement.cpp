// SPDX-License-Identifier: GPL-3.0-or-later
// The spline agrees with VTK's vtkThinPlateSplineTransform on the same landmarks: basis
// R2LogR (r^2 ln r, half of our r^2 ln r^2: the same interpolant, since the factor 2 goes
// into the weights) for the paper kernel, basis R for the biharmonic kernel.
#include <catch2/catch.hpp>

#ifdef WORKSPAN_HAVE_VTK
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkThinPlateSplineTransform.h>

#include <Eigen/Dense>

#include "support/support.h"
#include "tps/spline.h"

using namespace workspan;
using workspan::test::random_points;

namespace {

vtkNew<vtkPoints> to_vtk(const Eigen::MatrixX3d& P) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (Eigen::Index i = 0; i < P.rows(); ++i) points->InsertNextPoint(P(i, 0), P(i, 1), P(i, 2));
  return points;
}

}  // namespace

TEST_CASE("tps vs VTK: paper and biharmonic kernels match vtkThinPlateSplineTransform to 1e-9",
          "[tps][vtk]") {
  struct Case {
    int n;
    unsigned seed;
    double scale, offset;
  };
  for (const Case& c : {Case{12, 1, 1.0, 0.0}, Case{60, 2, 0.15, 0.4}, Case{150, 3, 2.0, -1.0}}) {
    const Eigen::MatrixX3d S = random_points(c.n, c.seed, c.scale, c.offset);
    Eigen::MatrixX3d T = S * 1.3;
    T.col(0) += 0.2 * c.scale * (S.col(1).array() / c.scale).sin().matrix();
    T += random_points(c.n, c.seed + 10, 0.05 * c.scale, 0.0);
    const Eigen::MatrixX3d X = random_points(200, c.seed + 20, 1.5 * c.scale, c.offset);
    for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
      INFO("n = " << c.n << ", kernel " << kernel_name(k));
      vtkNew<vtkThinPlateSplineTransform> vtk;
      auto source = to_vtk(S);
      auto target = to_vtk(T);
      vtk->SetSourceLandmarks(source);
      vtk->SetTargetLandmarks(target);
      if (k == Kernel::Paper)
        vtk->SetBasisToR2LogR();
      else
        vtk->SetBasisToR();
      vtk->Update();
      const ThinPlateSpline g = fit_tps(S, T, FitOptions{k});
      const Eigen::MatrixX3d ours = g.evaluate(X);
      double worst = 0.0;
      const double size = (T.colwise().maxCoeff() - T.colwise().minCoeff()).norm();
      for (Eigen::Index i = 0; i < X.rows(); ++i) {
        const double in[3] = {X(i, 0), X(i, 1), X(i, 2)};
        double out[3];
        vtk->TransformPoint(in, out);
        const Eigen::Vector3d theirs(out[0], out[1], out[2]);
        worst = std::max(worst, (theirs - ours.row(i).transpose()).norm() / size);
      }
      CHECK(worst <= 1e-9);
    }
  }
}
#endif

// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: a parsed mapping file evaluated (mapping/mapping.h): parse_map, then the value
// and the Jacobian at a few points (the master centre, points one master scale away along the
// axes, the first source landmarks), one point at a time and as a batch.
#include <Eigen/Core>
#include <algorithm>
#include <string>

#include "fuzz_common.h"
#include "mapping/mapping_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  return workspan::fuzz::expect_input_errors([&] {
    const workspan::Mapping g = workspan::parse_map(text, "fuzz.json");
    const Eigen::Vector3d c = g.master_centre();
    const double s = g.master_scale();
    Eigen::MatrixX3d X(5 + std::min<Eigen::Index>(g.source().rows(), 3), 3);
    X.row(0) = c.transpose();
    X.row(1) = (c + Eigen::Vector3d(s, 0, 0)).transpose();
    X.row(2) = (c + Eigen::Vector3d(0, -s, 0)).transpose();
    X.row(3) = (c + Eigen::Vector3d(0, 0, 2 * s)).transpose();
    X.row(4) = (c + Eigen::Vector3d(0.3, -0.2, 0.1) * s).transpose();
    for (Eigen::Index i = 5; i < X.rows(); ++i) X.row(i) = g.source().row(i - 5);
    Eigen::Vector3d y;
    Eigen::Matrix3d J;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const Eigen::Vector3d x = X.row(i).transpose();
      (void)g(x);
      (void)g.jacobian(x);
      g.evaluate(x, y, J);
    }
    (void)g.evaluate(X);
    (void)g.evaluate_jacobians(X);
  });
}

// SPDX-License-Identifier: GPL-3.0-or-later
// How a set of landmarks spreads in 3D, for the fits' checks that the affine part of the spline
// is determined (tps/system.cpp, tps/sparse/wendland_system.cpp): the one place that compiles
// Eigen's singular value decomposition for them.
#pragma once

#include <Eigen/Core>

namespace workspan {

/// The singular values of the #n by 3 matrix C, largest first, as Eigen's JacobiSVD gives them
/// (no singular vectors). Coplanar rows of a centred C have a third value near 0, collinear
/// ones a second too.
Eigen::Vector3d singular_values(const Eigen::MatrixX3d& C);

}  // namespace workspan

// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/spread.h"

#include <Eigen/SVD>

namespace workspan {

Eigen::Vector3d singular_values(const Eigen::MatrixX3d& C) {
  return Eigen::JacobiSVD<Eigen::MatrixX3d>(C).singularValues();
}

}  // namespace workspan

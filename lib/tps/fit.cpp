// SPDX-License-Identifier: GPL-3.0-or-later
// The dense fit of the spline: the system L [w; b] = Q of eq. 4-7 for one target, through
// TpsSystem (tps/system.cpp: the checks, the normalisation and the two dense solvers).
#include <string>

#include "common/threads.h"
#include "tps/lapack.h"
#include "tps/spline.h"
#include "tps/system.h"

namespace workspan {

std::string lapack_description() {
  const int threads = thread_count();
  return std::string(lapack().get_config()) + ", core " + lapack().get_corename() + ", " +
         std::to_string(threads) + (threads == 1 ? " thread" : " threads");
}

ThinPlateSpline fit_tps(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                        const FitOptions& options) {
  check_fit_input(source, target, options);
  return TpsSystem(source, options).solve(target);
}

}  // namespace workspan

// SPDX-License-Identifier: GPL-3.0-or-later
// The CHOLMOD plugin (cholmod_solver.h): Eigen's wrapper of CHOLMOD's Cholesky factorisation
// behind a C interface.
#include "tps/sparse/cholmod_plugin/cholmod_solver.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <new>

namespace {

// The lower triangle in CHOLMOD's index type (SuiteSparse_long, so that CHOLMOD's cholmod_l_*
// routines take it as it is; int64 in the interface).
using SparseK = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;
static_assert(sizeof(SuiteSparse_long) == sizeof(std::int64_t));

// CholmodDecomposition in its default mode leaves the choice between a simplicial and a
// supernodal factor to CHOLMOD (supernodal = CHOLMOD_AUTO, final_asis = 1), as cholmod_l_start's
// defaults do; CholmodSupernodalLLT always factors supernodally, which changes the last bits of
// the small fits (where CHOLMOD picks the simplicial factor) and is no faster (measurements in
// tps/sparse/wendland_system.cpp). Quiet: errors are read from the status, never printed; the
// factor is exposed for what Eigen does not report (the failing column, the condition).
class Cholesky : public Eigen::CholmodDecomposition<SparseK, Eigen::Lower> {
 public:
  Cholesky() {
    cholmod().print = 0;
    cholmod().error_handler = nullptr;
    cholmod().quick_return_if_not_posdef = 1;
  }
  cholmod_factor* factor() { return m_cholmodFactor; }
};

}  // namespace

struct WorkspanCholmod {
  SparseK A;
  Cholesky chol;
};

namespace {

WorkspanCholmod* create(std::int64_t n, std::int64_t nonzeros) {
  try {
    auto* h = new WorkspanCholmod;
    h->A.resize(Eigen::Index(n), Eigen::Index(n));
    h->A.resizeNonZeros(Eigen::Index(nonzeros));
    return h;
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

std::int64_t* colptr(WorkspanCholmod* h) {
  return h->A.outerIndexPtr();
}
std::int64_t* rowind(WorkspanCholmod* h) {
  return h->A.innerIndexPtr();
}
double* values(WorkspanCholmod* h) {
  return h->A.valuePtr();
}

int analyse(WorkspanCholmod* h, double* factor_nonzeros) {
  h->chol.analyzePattern(h->A);
  if (!h->chol.factor()) return -1;
  *factor_nonzeros = h->chol.cholmod().lnz;
  return 0;
}

int factorize(WorkspanCholmod* h, std::int64_t* failed_row, int* status) {
  h->chol.factorize(h->A);
  *status = h->chol.cholmod().status;
  if (*status == CHOLMOD_NOT_POSDEF) {
    const auto minor = static_cast<std::int64_t>(h->chol.factor()->minor);
    const auto* perm = static_cast<const SuiteSparse_long*>(h->chol.factor()->Perm);
    *failed_row = (perm && minor >= 0 && minor < h->A.rows()) ? perm[minor] : -1;
    return 1;
  }
  return *status < CHOLMOD_OK ? -1 : 0;
}

double rcond(WorkspanCholmod* h) {
  return cholmod_l_rcond(h->chol.factor(), &h->chol.cholmod());
}

int solve(WorkspanCholmod* h, std::int64_t columns, const double* B, double* X) {
  const Eigen::Index n = h->A.rows();
  const Eigen::Map<const Eigen::MatrixXd> b(B, n, Eigen::Index(columns));
  try {
    Eigen::Map<Eigen::MatrixXd>(X, n, Eigen::Index(columns)) = h->chol.solve(b);
  } catch (const std::bad_alloc&) {
    return -1;
  }
  return h->chol.info() == Eigen::Success ? 0 : -1;
}

void destroy(WorkspanCholmod* h) {
  delete h;
}

const WorkspanCholmodApi kApi{create,    colptr, rowind, values, analyse,
                              factorize, rcond,  solve,  destroy};

}  // namespace

extern "C" const WorkspanCholmodApi* workspan_cholmod_api() {
  return &kApi;
}

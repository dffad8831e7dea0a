// SPDX-License-Identifier: GPL-3.0-or-later
// The interface of the CHOLMOD plugin (cholmod_solver.cpp), loaded with dlopen by tps/sparse/
// the first time a Wendland system is solved: CHOLMOD, with the LAPACK, BLAS, METIS and
// Fortran run-time libraries it binds, is then not loaded by every run of the program
// (bench/README.md, "Command line"). A plain C interface: raw arrays in and out, so that no
// CHOLMOD or Eigen type crosses between the program and the plugin.
#pragma once

#include <cstdint>

/// File name of the plugin, looked up beside the program (or module) that solves the system
/// and then at the path it was built to.
#define WORKSPAN_CHOLMOD_PLUGIN_NAME "libworkspan_cholmod_solver.so"

/// A sparse symmetric positive definite matrix and its Cholesky factor, owned by the plugin.
struct WorkspanCholmod;

/// What the plugin does, as a table of functions (one symbol to look up).
struct WorkspanCholmodApi {
  /// A matrix of `n` columns with room for `nonzeros` stored entries of its lower triangle in
  /// compressed columns (int64 indices, rows increasing within a column), which the caller
  /// fills through colptr / rowind / values. nullptr when out of memory.
  WorkspanCholmod* (*create)(std::int64_t n, std::int64_t nonzeros);
  std::int64_t* (*colptr)(WorkspanCholmod*);  ///< n + 1 column starts
  std::int64_t* (*rowind)(WorkspanCholmod*);  ///< `nonzeros` row indices
  double* (*values)(WorkspanCholmod*);        ///< `nonzeros` values
  /// Symbolic analysis (fill-reducing order): 0 on success, with the factor's non-zeros in
  /// `*factor_nonzeros`; -1 when CHOLMOD could not (out of memory).
  int (*analyse)(WorkspanCholmod*, double* factor_nonzeros);
  /// Numeric factorisation after analyse: 0 on success; 1 when the matrix is not positive
  /// definite, with the row (0-based, of the matrix as given) where it failed in
  /// `*failed_row` (-1 when unknown); -1 on another failure, CHOLMOD's status in `*status`.
  int (*factorize)(WorkspanCholmod*, std::int64_t* failed_row, int* status);
  double (*rcond)(WorkspanCholmod*);  ///< CHOLMOD's reciprocal condition estimate
  /// X = A^-1 B for `columns` right-hand sides, n by columns in column-major order each: 0 on
  /// success, -1 when CHOLMOD could not (out of memory).
  int (*solve)(WorkspanCholmod*, std::int64_t columns, const double* B, double* X);
  void (*destroy)(WorkspanCholmod*);
};

/// The plugin's function table.
extern "C" const WorkspanCholmodApi* workspan_cholmod_api();
using WorkspanCholmodApiFn = const WorkspanCholmodApi* (*)();

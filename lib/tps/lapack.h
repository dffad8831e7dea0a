// SPDX-License-Identifier: GPL-3.0-or-later
// LAPACK and BLAS for the dense fit (tps/system.cpp), from OpenBLAS opened with dlopen on the
// first dense fit: OpenBLAS starts a thread pool when it is loaded, which every run of a
// program that links it pays (measured: bench/README.md, "Command line"), and only the dense
// fit uses it.
// The Fortran interface: 32-bit integers, and the trailing size_t arguments are the hidden
// lengths of the character arguments.
#pragma once

#include <cstddef>
#include <thread>

namespace workspan {

struct Lapack {
  void (*dpotrf)(const char* uplo, const int* n, double* a, const int* lda, int* info, std::size_t);
  void (*dpotrs)(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
                 double* b, const int* ldb, int* info, std::size_t);
  void (*dpocon)(const char* uplo, const int* n, const double* a, const int* lda,
                 const double* anorm, double* rcond, double* work, int* iwork, int* info,
                 std::size_t);
  void (*spotrf)(const char* uplo, const int* n, float* a, const int* lda, int* info, std::size_t);
  void (*spotrs)(const char* uplo, const int* n, const int* nrhs, const float* a, const int* lda,
                 float* b, const int* ldb, int* info, std::size_t);
  void (*spocon)(const char* uplo, const int* n, const float* a, const int* lda, const float* anorm,
                 float* rcond, float* work, int* iwork, int* info, std::size_t);
  double (*dlansy)(const char* norm, const char* uplo, const int* n, const double* a,
                   const int* lda, double* work, std::size_t, std::size_t);
  void (*dgetrf)(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
  void (*dgetrs)(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda,
                 const int* ipiv, double* b, const int* ldb, int* info, std::size_t);
  void (*dgecon)(const char* norm, const int* n, const double* a, const int* lda,
                 const double* anorm, double* rcond, double* work, int* iwork, int* info,
                 std::size_t);
  double (*dlange)(const char* norm, const int* m, const int* n, const double* a, const int* lda,
                   double* work, std::size_t);
  void (*dsymm)(const char* side, const char* uplo, const int* m, const int* n, const double* alpha,
                const double* a, const int* lda, const double* b, const int* ldb,
                const double* beta, double* c, const int* ldc, std::size_t, std::size_t);
  void (*dsyr2k)(const char* uplo, const char* trans, const int* n, const int* k,
                 const double* alpha, const double* a, const int* lda, const double* b,
                 const int* ldb, const double* beta, double* c, const int* ldc, std::size_t,
                 std::size_t);
  void (*sgemm)(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                const float* beta, float* c, const int* ldc, std::size_t, std::size_t);
  void (*ssyrk)(const char* uplo, const char* trans, const int* n, const int* k, const float* alpha,
                const float* a, const int* lda, const float* beta, float* c, const int* ldc,
                std::size_t, std::size_t);
  void (*strsm)(const char* side, const char* uplo, const char* transa, const char* diag,
                const int* m, const int* n, const float* alpha, const float* a, const int* lda,
                float* b, const int* ldb, std::size_t, std::size_t, std::size_t, std::size_t);
  void (*dgemm)(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                const double* alpha, const double* a, const int* lda, const double* b,
                const int* ldb, const double* beta, double* c, const int* ldc, std::size_t,
                std::size_t);
  void (*dsyrk)(const char* uplo, const char* trans, const int* n, const int* k,
                const double* alpha, const double* a, const int* lda, const double* beta, double* c,
                const int* ldc, std::size_t, std::size_t);
  void (*dtrsm)(const char* side, const char* uplo, const char* transa, const char* diag,
                const int* m, const int* n, const double* alpha, const double* a, const int* lda,
                double* b, const int* ldb, std::size_t, std::size_t, std::size_t, std::size_t);
  void (*set_num_threads)(int);  ///< openblas_set_num_threads
  int (*get_num_threads)();      ///< openblas_get_num_threads
  char* (*get_config)();         ///< openblas_get_config
  char* (*get_corename)();       ///< openblas_get_corename
};

/// OpenBLAS's functions, the library opened on the first call (thread-safe). Throws
/// ComputeError naming the library when it cannot be opened or lacks a function.
const Lapack& lapack();

/// OpenBLAS on one thread while it lives (calls made from several of workspan's threads at
/// once, or too small to gain from more), then on as many as before.
struct OneBlasThread {
  OneBlasThread();
  ~OneBlasThread();
  OneBlasThread(const OneBlasThread&) = delete;
  OneBlasThread& operator=(const OneBlasThread&) = delete;

 private:
  int before_;
};

/// While it lives, opens OpenBLAS (lapack()) on a thread of its own, where it is not open yet:
/// a fresh process's first dense fit then does not wait for it (the dlopen of OpenBLAS and
/// libgfortran, their relocations and OpenBLAS's thread pool took about 5 ms here), which runs
/// beside the work before the factorisation (the kernel matrix). The destructor waits for that
/// thread. A failure to open is left to the next lapack() call, which reports it; where the
/// system refuses the thread, nothing is done.
class LapackPreload {
 public:
  LapackPreload();
  ~LapackPreload();
  LapackPreload(const LapackPreload&) = delete;
  LapackPreload& operator=(const LapackPreload&) = delete;

 private:
  std::thread thread_;
};

}  // namespace workspan

// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/lapack.h"

#include <dlfcn.h>

#include <atomic>
#include <string>
#include <system_error>
#include <type_traits>

#include "common/error.h"
#include "common/threads.h"

namespace workspan {
namespace {

std::atomic<bool> g_open{false};  // lapack() has opened OpenBLAS

Lapack open_lapack() {
  // The OpenBLAS the build found (WORKSPAN_OPENBLAS_PATH, the pthread build on Debian, named so
  // that the libblas.so.3 / liblapack.so.3 alternatives do not matter), else its SONAME.
  std::string errors;
  void* lib = nullptr;
  for (const char* name : {WORKSPAN_OPENBLAS_PATH, "libopenblas.so.0"}) {
    if ((lib = ::dlopen(name, RTLD_NOW | RTLD_LOCAL))) break;
    if (const char* e = ::dlerror()) errors += (errors.empty() ? "" : "; ") + std::string(e);
  }
  if (!lib) {
    throw ComputeError("cannot run the dense fit: OpenBLAS did not load (" + errors +
                       "); install libopenblas0 (scripts/install-deps.sh) or use the wendland "
                       "kernel");
  }
  Lapack l{};
  const auto get = [&](auto& fn, const char* symbol) {
    void* f = ::dlsym(lib, symbol);
    if (!f) {
      throw ComputeError(std::string("cannot run the dense fit: OpenBLAS has no ") + symbol +
                         "; install libopenblas0 (scripts/install-deps.sh)");
    }
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(f);
  };
  get(l.dpotrf, "dpotrf_");
  get(l.dpotrs, "dpotrs_");
  get(l.dpocon, "dpocon_");
  get(l.spotrf, "spotrf_");
  get(l.spotrs, "spotrs_");
  get(l.spocon, "spocon_");
  get(l.dlansy, "dlansy_");
  get(l.dgetrf, "dgetrf_");
  get(l.dgetrs, "dgetrs_");
  get(l.dgecon, "dgecon_");
  get(l.dlange, "dlange_");
  get(l.dsymm, "dsymm_");
  get(l.dsyr2k, "dsyr2k_");
  get(l.sgemm, "sgemm_");
  get(l.ssyrk, "ssyrk_");
  get(l.strsm, "strsm_");
  get(l.dgemm, "dgemm_");
  get(l.dsyrk, "dsyrk_");
  get(l.dtrsm, "dtrsm_");
  get(l.set_num_threads, "openblas_set_num_threads");
  get(l.get_num_threads, "openblas_get_num_threads");
  get(l.get_config, "openblas_get_config");
  get(l.get_corename, "openblas_get_corename");
  return l;
}

}  // namespace

const Lapack& lapack() {
  static const Lapack l = [] {
    const Lapack opened = open_lapack();
    g_open.store(true, std::memory_order_release);
    return opened;
  }();
  return l;
}

OneBlasThread::OneBlasThread() : before_(lapack().get_num_threads()) {
  if (before_ != 1) lapack().set_num_threads(1);
}
OneBlasThread::~OneBlasThread() {
  if (before_ != 1) lapack().set_num_threads(before_);
}

LapackPreload::LapackPreload() {
  if (g_open.load(std::memory_order_acquire)) return;
  try {
    thread_ = std::thread([] {
      try {
        (void)lapack();
      } catch (...) {  // the caller's own lapack() tries again and reports it
      }
    });
  } catch (const std::system_error&) {  // no thread: lapack() opens it when called
  }
}

LapackPreload::~LapackPreload() {
  if (thread_.joinable()) thread_.join();
}

}  // namespace workspan

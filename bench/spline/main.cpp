// SPDX-License-Identifier: GPL-3.0-or-later
// workspan_bench_spline: the spline (section II) against its peers, on the same landmarks in
// the same run. Peers: VTK's vtkThinPlateSplineTransform (basis R2LogR for the paper kernel,
// R for the biharmonic one) and scipy's RBFInterpolator (kernel thin_plate_spline or linear,
// degree 1) through bench/peers/scipy_rbf.py. Every row carries the peer's number, the ratio
// peer / workspan (> 1: workspan is faster) and the largest difference between the peer's and
// workspan's values at common query points, relative to the largest value.
//
//   workspan_bench_spline [--quick] [--out DIR]      (default DIR: results/bench)
//
// writes DIR/spline.csv and DIR/spline.md. --quick runs tiny sizes in seconds (the ctest
// smoke test bench_spline_quick); without it the whole run takes several minutes.
#include <sys/resource.h>
#include <unistd.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkThinPlateSplineTransform.h>
#include <vtkVersionMacros.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/runtime.h"
#include "bench_support/scipy_peer.h"
#include "bench_support/tables.h"
#include "bench_support/timing.h"
#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "common/threads.h"
#include "tps/simd.h"
#include "tps/sparse/sparse_evaluator.h"
#include "tps/sparse/wendland_fit.h"
#include "tps/spline.h"

namespace fs = std::filesystem;
namespace bench = workspan::bench;
using bench::Clock;
using bench::percentile;
using bench::ScipyPeer;
using bench::seconds_between;
using bench::time_median;
using bench::write_f64;
using workspan::FitOptions;
using workspan::format_g;
using workspan::Kernel;
using workspan::Precision;
using workspan::Solver;
using workspan::ThinPlateSpline;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------
// Landmarks: the paper's landmarks lie on a workspace boundary, so the benchmark uses points
// on an ellipsoid (semi-axes 0.19, 0.13, 0.095 m: the Phantom 1.5A's workspace), spread by a
// Fibonacci spiral and jittered, mapped by a smooth nonlinear warp.

Eigen::MatrixX3d boundary_landmarks(Eigen::Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.15);
  Eigen::MatrixX3d P(n, 3);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (static_cast<double>(i) + 0.5 + jitter(rng)) / n;
    const double zc = std::clamp(z, -1.0, 1.0);
    const double r = std::sqrt(1.0 - zc * zc);
    const double phi = golden * static_cast<double>(i) + jitter(rng) * golden;
    P.row(i) << 0.19 * r * std::cos(phi), 0.13 * r * std::sin(phi), 0.095 * zc;
  }
  return P;
}

Eigen::MatrixX3d warp(const Eigen::MatrixX3d& S) {
  Eigen::MatrixX3d T(S.rows(), 3);
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    const double x = S(i, 0), y = S(i, 1), z = S(i, 2);
    T.row(i) << 0.5 + 0.6 * x + 0.05 * std::sin(12 * y), 0.7 * y + 0.8 * x * z,
        0.2 + 0.9 * z + 0.03 * std::cos(10 * x);
  }
  return T;
}

// Query points spread over the landmarks' bounding box (inside and just outside the boundary).
Eigen::MatrixX3d query_points(Eigen::Index m, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.05, 1.05);
  Eigen::MatrixX3d Q(m, 3);
  for (Eigen::Index i = 0; i < m; ++i) Q.row(i) << 0.19 * u(rng), 0.13 * u(rng), 0.095 * u(rng);
  return Q;
}

// Wendland support giving about `neighbours` landmarks within R of each landmark on the
// ellipsoid: pi R^2 n / area = neighbours.
double wendland_support(Eigen::Index n, double neighbours = 40.0) {
  const double a = 0.19, b = 0.13, c = 0.095, p = 1.6075;  // Knud Thomsen's area formula
  const double area =
      4 * M_PI *
      std::pow((std::pow(a * b, p) + std::pow(a * c, p) + std::pow(b * c, p)) / 3.0, 1.0 / p);
  return std::sqrt(neighbours * area / (M_PI * static_cast<double>(n)));
}

Eigen::MatrixX3d read_f64(const fs::path& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return {};
  const auto bytes = static_cast<Eigen::Index>(f.tellg());
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> R(bytes / 24, 3);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(R.data()), bytes / 24 * 24);
  return R;
}

// Largest |a - b| relative to the largest |b| (b: the peer's values).
double agreement(const Eigen::MatrixXd& ours, const Eigen::MatrixXd& peer) {
  if (ours.rows() != peer.rows() || ours.cols() != peer.cols() || peer.size() == 0) return kNaN;
  return (ours - peer).cwiseAbs().maxCoeff() / peer.cwiseAbs().maxCoeff();
}

std::string fmt(double v, int digits = 3) {
  return std::isfinite(v) ? format_g(v, digits) : "";
}

// ---------------------------------------------------------------------------------------
// VTK peer.

struct VtkSpline {
  vtkNew<vtkThinPlateSplineTransform> t;
  vtkNew<vtkPoints> src, dst;
  VtkSpline(const Eigen::MatrixX3d& S, const Eigen::MatrixX3d& T, Kernel kernel) {
    src->SetDataTypeToDouble();  // vtkPoints store float by default
    dst->SetDataTypeToDouble();
    src->SetNumberOfPoints(S.rows());
    dst->SetNumberOfPoints(T.rows());
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
      src->SetPoint(i, S(i, 0), S(i, 1), S(i, 2));
      dst->SetPoint(i, T(i, 0), T(i, 1), T(i, 2));
    }
    t->SetSourceLandmarks(src);
    t->SetTargetLandmarks(dst);
    if (kernel == Kernel::Biharmonic) {
      t->SetBasisToR();
    } else {
      t->SetBasisToR2LogR();
    }
    t->Update();  // solves the landmark system
  }
  Eigen::MatrixX3d evaluate(const Eigen::MatrixX3d& Q) {
    Eigen::MatrixX3d out(Q.rows(), 3);
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      const double in[3] = {Q(i, 0), Q(i, 1), Q(i, 2)};
      double o[3];
      t->TransformPoint(in, o);
      out.row(i) << o[0], o[1], o[2];
    }
    return out;
  }
};

// ---------------------------------------------------------------------------------------
// The table.

struct Row {
  std::string group;  // fit, eval, latency, jacobian
  std::string name;
  long n = 0;
  long m = 0;
  std::string unit;
  double ours = kNaN;
  double scipy = kNaN;
  double scipy_agree = kNaN;
  double vtk = kNaN;
  double vtk_agree = kNaN;
  std::string target;  // e.g. "<= 20 ms"
  std::string met;     // met / missed / ""
  std::string note;
};

std::string ratio(double peer, double ours) {
  return std::isfinite(peer) && std::isfinite(ours) && ours > 0 ? fmt(peer / ours) : "";
}

void write_csv(const fs::path& path, const std::vector<Row>& rows) {
  std::ostringstream f;
  f << "group,case,n,m,unit,workspan,scipy,scipy_over_workspan,scipy_max_rel_diff,vtk,"
       "vtk_over_workspan,vtk_max_rel_diff,target,met,note\n";
  const auto q = [](const std::string& s) { return "\"" + s + "\""; };
  for (const Row& r : rows) {
    f << r.group << "," << q(r.name) << "," << r.n << "," << r.m << "," << q(r.unit) << ","
      << fmt(r.ours, 6) << "," << fmt(r.scipy, 6) << "," << ratio(r.scipy, r.ours) << ","
      << fmt(r.scipy_agree, 2) << "," << fmt(r.vtk, 6) << "," << ratio(r.vtk, r.ours) << ","
      << fmt(r.vtk_agree, 2) << "," << q(r.target) << "," << r.met << "," << q(r.note) << "\n";
  }
  workspan::write_text_file(path, f.str());  // checked: a full disk is an error, not a short table
}

void write_md(const fs::path& path, const std::vector<Row>& rows, const bench::Header& header,
              const std::vector<std::string>& notes) {
  std::ostringstream f;
  f << "# Spline benchmark\n\n";
  bench::write_header(f, header);
  f << "\n| group | case | n | m | unit | workspan | scipy | scipy/ws | scipy diff | vtk | vtk/ws "
       "| vtk diff | target | met | note |\n";
  f << "|---|---|--:|--:|---|--:|--:|--:|--:|--:|--:|--:|---|---|---|\n";
  for (const Row& r : rows) {
    f << "| " << r.group << " | " << r.name << " | " << r.n << " | "
      << (r.m ? std::to_string(r.m) : "") << " | " << r.unit << " | " << fmt(r.ours) << " | "
      << fmt(r.scipy) << " | " << ratio(r.scipy, r.ours) << " | " << fmt(r.scipy_agree, 2) << " | "
      << fmt(r.vtk) << " | " << ratio(r.vtk, r.ours) << " | " << fmt(r.vtk_agree, 2) << " | "
      << r.target << " | " << r.met << " | " << r.note << " |\n";
  }
  f << "\n";
  for (const auto& n : notes) f << "- " << n << "\n";
  workspan::write_text_file(path, f.str());
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

// ---------------------------------------------------------------------------------------
// The sparse Wendland fit in a child process (this program with --child-wendland N), so its
// peak RSS is its own.

struct SparseRun {
  double seconds = kNaN;
  double rss_bytes = kNaN;
  double max_rel_residual = kNaN;
  bool ok = false;
  std::string error;
};

int child_wendland(long n) {
  const Eigen::MatrixX3d S = boundary_landmarks(n, 7);
  const Eigen::MatrixX3d T = warp(S);
  FitOptions o;
  o.kernel = Kernel::Wendland;
  o.support = wendland_support(n);
  try {
    const auto t0 = Clock::now();
    const ThinPlateSpline g = workspan::fit_wendland_sparse(S, T, o);
    const double seconds = seconds_between(t0, Clock::now());
    const workspan::SparseSplineEvaluator fast(g);
    const double res = (fast.evaluate(S) - T).cwiseAbs().maxCoeff() / T.cwiseAbs().maxCoeff();
    std::printf("%.17g %.17g %.17g\n", seconds, peak_rss_bytes(), res);
    return 0;
  } catch (const std::exception& e) {
    std::printf("error %s\n", e.what());
    return 1;
  }
}

SparseRun run_child_wendland(long n) {
  SparseRun r;
  bench::PeerOptions o;
  o.stderr_to = bench::PeerOptions::Stderr::Merge;
  o.timeout = 1800.0;
  const bench::PeerResult child = bench::run_peer(
      {fs::read_symlink("/proc/self/exe").string(), "--child-wendland", std::to_string(n)}, o);
  const std::string first = child.out.substr(0, child.out.find('\n'));
  std::istringstream s(first);
  if (child.ok() && (s >> r.seconds >> r.rss_bytes >> r.max_rel_residual)) {
    r.ok = true;
  } else {
    r.error = first.empty() ? child.error : first;
  }
  return r;
}

const char* scipy_kernel(Kernel k) {
  return k == Kernel::Biharmonic ? "linear" : "thin_plate_spline";
}

std::string solver_name(Solver s) {
  return s == Solver::NullSpace ? "null-space" : "LU";
}

// ---------------------------------------------------------------------------------------
// The run: its sizes, what every group shares, one function per group.

struct Config {
  bool quick = false;
  fs::path out = "results/bench";
};

// Sizes. VTK solves its landmark system with a slow general routine (~26 s at n = 1000 on
// this machine), so its fit is capped; scipy's rows are capped by total work so the run
// stays within minutes. Caps limit sizes only: every peer runs with its defaults.
struct Sizes {
  bool quick;
  std::vector<long> fit;
  long lu_max, vtk_fit_max;
  std::vector<long> sparse;
  std::vector<long> eval_n;
  long eval_m_max_pairs;  // ours: up to m = 10^7 at n = 100
  double scipy_max_pairs, vtk_max_pairs;
  std::vector<long> latency_n;
  long latency_calls, scipy_latency_calls;
  Eigen::Index agree_m;

  explicit Sizes(bool q)
      : quick(q),
        fit(q ? std::vector<long>{10, 50} : std::vector<long>{10, 100, 1000, 2000, 4000, 8000}),
        lu_max(q ? 50 : 4000),
        vtk_fit_max(q ? 50 : 500),
        sparse(q ? std::vector<long>{500} : std::vector<long>{1000, 10000, 30000, 100000}),
        eval_n(q ? std::vector<long>{20} : std::vector<long>{100, 1000}),
        eval_m_max_pairs(q ? 20000 : 1000000000),
        scipy_max_pairs(q ? 2e4 : 1e8),
        vtk_max_pairs(q ? 2e4 : 2e7),
        latency_n(q ? std::vector<long>{20} : std::vector<long>{100, 1000}),
        latency_calls(q ? 2000 : 200000),
        scipy_latency_calls(q ? 50 : 3000),
        agree_m(q ? 50 : 1000) {}

  bool scipy_measures(long n, long m) const {
    return static_cast<double>(n) * static_cast<double>(m) <= scipy_max_pairs;
  }
};

struct EvalCase {
  Kernel kernel;
  long n, m;
};

std::string eval_key(Kernel k, long n, long m) {
  return std::string(workspan::kernel_name(k)) + "-" + std::to_string(n) + "-" + std::to_string(m);
}

// A scratch folder removed with everything in it when the run ends, also by a signal
// (bench_support/tables.h).
struct ScratchDir {
  workspan::bench::RemovedWhenDone removed{fs::temp_directory_path() /
                                           ("workspan-bench-spline-" + std::to_string(::getpid()))};
  const fs::path& path = removed.path;
  ScratchDir() { fs::create_directories(path); }
};

using LandmarkSet = std::pair<Eigen::MatrixX3d, Eigen::MatrixX3d>;

// What the groups share: sizes, landmarks and queries (also written for scipy), the scipy
// peer's results, and the table being written.
struct Bench {
  Sizes size;
  unsigned threads;
  ScratchDir scratch;
  const fs::path& tmp = scratch.path;
  ScipyPeer scipy;
  std::map<long, LandmarkSet> sets;
  Eigen::MatrixX3d Qa;  // agreement queries (fits)
  Eigen::MatrixX3d Ql;  // latency and Jacobian queries
  std::vector<EvalCase> eval_cases;
  std::map<long, Eigen::MatrixX3d> eval_queries;     // m -> m query points
  std::map<std::string, std::string> scipy_fit_id;   // "kernel/n" -> task id
  std::map<std::string, std::string> scipy_eval_id;  // eval_key -> task id
  std::map<long, std::string> scipy_latency_id;      // n -> task id
  std::vector<Row> rows;
  std::vector<std::string> notes;

  explicit Bench(bool quick)
      : size(quick), threads(static_cast<unsigned>(workspan::thread_count())) {
    scipy.dir = tmp;
  }

  // The n landmark pairs, written as s<n>.f64 and t<n>.f64 for scipy on first use.
  const LandmarkSet& landmarks(long n) {
    auto it = sets.find(n);
    if (it == sets.end()) {
      Eigen::MatrixX3d S = boundary_landmarks(n, 7);
      Eigen::MatrixX3d T = warp(S);
      write_f64(tmp / ("s" + std::to_string(n) + ".f64"), S);
      write_f64(tmp / ("t" + std::to_string(n) + ".f64"), T);
      it = sets.emplace(n, std::make_pair(std::move(S), std::move(T))).first;
    }
    return it->second;
  }

  // A scipy task on the n landmark pairs with kernel k.
  nlohmann::json scipy_task(long n, Kernel k) {
    landmarks(n);
    nlohmann::json t;
    t["source"] = (tmp / ("s" + std::to_string(n) + ".f64")).string();
    t["target"] = (tmp / ("t" + std::to_string(n) + ".f64")).string();
    t["kernel"] = scipy_kernel(k);
    return t;
  }

  void add(const Row& r) {
    std::cerr << "  " << r.group << " " << r.name << " n=" << r.n << " m=" << r.m << ": "
              << fmt(r.ours) << " " << r.unit << "\n";
    rows.push_back(r);
  }
};

// ---- The scipy peer's tasks, planned before any timing and run in one process.

void check_scipy(Bench& b) {
  // The quick run must not fail on a machine without scipy.
  b.scipy.available = bench::python_can_import("scipy");
  if (!b.scipy.available) {
    b.scipy.note =
        "scipy peer skipped: /usr/bin/python3 cannot import scipy (apt install python3-scipy)";
    b.notes.push_back(b.scipy.note);
  }
}

void plan_scipy_fits(Bench& b) {
  b.Qa = query_points(b.size.agree_m, 99);
  write_f64(b.tmp / "qa.f64", b.Qa);
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    for (long n : b.size.fit) {
      auto t = b.scipy_task(n, k);
      t["kind"] = "fit";
      t["repeats"] = n <= 1000 ? 5 : (n <= 2000 ? 3 : 1);
      t["query"] = (b.tmp / "qa.f64").string();
      const std::string kernel = workspan::kernel_name(k);
      t["out"] = (b.tmp / ("scipy-fit-" + kernel + std::to_string(n) + ".f64")).string();
      b.scipy_fit_id[kernel + "/" + std::to_string(n)] = b.scipy.add(t);
    }
  }
}

// Evaluation sizes m = 10^3 .. 10^7 (capped by eval_m_max_pairs for our own rows); the
// biharmonic kernel (a square root, no logarithm) at the sizes scipy is measured at.
void plan_eval_cases(Bench& b) {
  const Sizes& z = b.size;
  for (long n : z.eval_n)
    for (long m = z.quick ? 100 : 1000; m <= 10000000 && n * m <= z.eval_m_max_pairs; m *= 10)
      b.eval_cases.push_back({Kernel::Paper, n, m});
  for (long n : z.eval_n)
    for (long m = z.quick ? 100 : 100000; m <= 1000000 && n * m <= z.eval_m_max_pairs; m *= 10)
      if (z.scipy_measures(n, m)) b.eval_cases.push_back({Kernel::Biharmonic, n, m});
  for (const auto& [kernel, n, m] : b.eval_cases) {
    if (!b.eval_queries.count(m)) b.eval_queries[m] = query_points(m, 5);
    if (!z.scipy_measures(n, m)) continue;
    const fs::path qp = b.tmp / ("q" + std::to_string(m) + ".f64");
    if (!fs::exists(qp)) write_f64(qp, b.eval_queries[m]);
    auto t = b.scipy_task(n, kernel);
    t["kind"] = "eval";
    t["repeats"] = static_cast<double>(n) * static_cast<double>(m) <= 1e7 ? 3 : 1;
    t["query"] = qp.string();
    t["out"] = (b.tmp / ("scipy-eval-" + eval_key(kernel, n, m) + ".f64")).string();
    b.scipy_eval_id[eval_key(kernel, n, m)] = b.scipy.add(t);
  }
}

void plan_scipy_latency(Bench& b) {
  b.Ql = query_points(1000, 17);
  write_f64(b.tmp / "ql.f64", b.Ql);
  for (long n : b.size.latency_n) {
    auto t = b.scipy_task(n, Kernel::Paper);
    t["kind"] = "latency";
    t["calls"] = b.size.scipy_latency_calls;
    t["query"] = (b.tmp / "ql.f64").string();
    b.scipy_latency_id[n] = b.scipy.add(t);
  }
}

void run_scipy(Bench& b) {
  std::cerr << "workspan_bench_spline: running the scipy peer (" << b.scipy.tasks.size()
            << " tasks)...\n";
  b.scipy.run();
  if (!b.scipy.available && !b.scipy.note.empty() &&
      std::find(b.notes.begin(), b.notes.end(), b.scipy.note) == b.notes.end())
    b.notes.push_back(b.scipy.note);
}

// ---- Fit time against n, each dense kernel and solver.

// One dense fit: workspan's median time, scipy's and VTK's beside it; `ours` stays NaN and
// the note says why when the fit fails.
// Precision::Double: the row of the same fit with the double factorisation alone, beside the
// default (Auto), which factors in float and refines from kMixedPrecisionLandmarks on.
Row dense_fit_row(Bench& b, Kernel k, Solver solver, long n,
                  Precision precision = Precision::Auto) {
  const auto& [S, T] = b.landmarks(n);
  FitOptions o;
  o.kernel = k;
  o.solver = solver;
  o.support = wendland_support(n);
  o.precision = precision;
  Row r;
  r.group = "fit";
  r.name = std::string(workspan::kernel_name(k)) + " / dense " + solver_name(solver) +
           (precision == Precision::Double ? ", double" : "");
  r.n = n;
  r.unit = "ms";
  std::optional<ThinPlateSpline> g;
  try {
    r.ours = 1e3 * time_median([&] { g = workspan::fit_tps(S, T, o); }, 3, n >= 2000 ? 0.0 : 0.3);
  } catch (const std::exception& e) {
    r.note = std::string("fit failed: ") + e.what();
    return r;
  }
  if (g->refinement_steps() > 0) {
    r.note = "float factor, " + std::to_string(g->refinement_steps()) + " refinement steps";
  } else if (solver == Solver::NullSpace && precision == Precision::Auto &&
             n >= workspan::kMixedPrecisionLandmarks) {
    r.note = k == Kernel::Paper && n > workspan::kMixedPrecisionPaperLandmarks
                 ? "double factor (the paper kernel above kMixedPrecisionPaperLandmarks)"
                 : "double factor (the float one was not kept)";
  }
  if (k == Kernel::Wendland) {
    r.note += std::string(r.note.empty() ? "" : "; ") + "no scipy/VTK Wendland kernel";
    return r;
  }
  const Eigen::MatrixX3d ours = g->evaluate(b.Qa);
  const std::string kernel = workspan::kernel_name(k);
  if (const auto res = b.scipy.result(b.scipy_fit_id[kernel + "/" + std::to_string(n)])) {
    r.scipy = 1e3 * (*res)["fit_s"].get<double>();
    r.scipy_agree =
        agreement(ours, read_f64(b.tmp / ("scipy-fit-" + kernel + std::to_string(n) + ".f64")));
  }
  if (n <= b.size.vtk_fit_max) {
    std::optional<VtkSpline> v;
    r.vtk = 1e3 * time_median([&] { v.emplace(S, T, k); }, 1, n <= 100 ? 0.2 : 0.0, 5);
    r.vtk_agree = agreement(ours, v->evaluate(b.Qa));
  }
  if (k == Kernel::Paper && solver == Solver::NullSpace && precision == Precision::Auto &&
      n >= 1000 && n <= 4000) {
    r.target = ">= 3x scipy";  // issue 11
    r.met = std::isfinite(r.scipy) ? (r.scipy / r.ours >= 3.0 ? "met" : "missed") : "";
  }
  return r;
}

void bench_dense_fits(Bench& b) {
  std::cerr << "workspan_bench_spline: fits...\n";
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic, Kernel::Wendland}) {
    for (Solver solver : {Solver::NullSpace, Solver::LU}) {
      double previous_ms = 0.0;
      for (long n : b.size.fit) {
        if (solver == Solver::LU && n > b.size.lu_max) continue;
        // O(n^3): a fit that took over 25 s predicts minutes for the next size.
        if (previous_ms > 25e3) {
          b.notes.push_back(std::string(workspan::kernel_name(k)) + " / " + solver_name(solver) +
                            ": n = " + std::to_string(n) + " skipped, the previous size took " +
                            fmt(previous_ms / 1e3) + " s");
          continue;
        }
        const Row r = dense_fit_row(b, k, solver, n);
        if (std::isnan(r.ours)) {  // the fit failed: the row says why
          b.rows.push_back(r);
          continue;
        }
        previous_ms = r.ours;
        b.add(r);
        if (solver == Solver::NullSpace && k != Kernel::Wendland &&
            n >= workspan::kMixedPrecisionLandmarks) {
          b.add(dense_fit_row(b, k, solver, n, Precision::Double));
        }
      }
    }
  }
}

// ---- Sparse Wendland fit (CHOLMOD) against n, each in a child process for its peak RSS;
// agreement with the dense Wendland fit where that fits in memory.

Row sparse_fit_row(Bench& b, long n) {
  Row r;
  r.group = "fit";
  r.name = "wendland / sparse CHOLMOD";
  r.n = n;
  r.unit = "ms";
  const SparseRun run = run_child_wendland(n);
  if (!run.ok) {
    r.note = "failed: " + run.error;
  } else {
    r.ours = 1e3 * run.seconds;
    r.note = "support " + fmt(wendland_support(n)) + " m (~40 neighbours); peak RSS " +
             fmt(run.rss_bytes / 1e9) + " GB; max residual " + fmt(run.max_rel_residual, 2);
    if (n <= 4000) {
      const auto& [S, T] = b.landmarks(n);
      FitOptions o;
      o.kernel = Kernel::Wendland;
      o.support = wendland_support(n);
      const auto sparse = workspan::fit_wendland_sparse(S, T, o);
      const auto dense = workspan::fit_tps(S, T, o);
      r.note += "; vs dense fit " + fmt(agreement(sparse.evaluate(b.Qa), dense.evaluate(b.Qa)), 2);
    }
    if (n == 100000) {
      r.target = "< 30 s and < 4 GB";
      r.met = run.seconds < 30.0 && run.rss_bytes < 4e9 ? "met" : "missed";
    }
  }
  r.note += r.note.empty() ? "no scipy/VTK Wendland kernel" : "; no scipy/VTK Wendland kernel";
  return r;
}

void bench_sparse_fits(Bench& b) {
  for (long n : b.size.sparse) b.add(sparse_fit_row(b, n));
}

// ---- Evaluation throughput against m and n (paper and biharmonic kernels, all threads).

// Issue 11's targets, on the largest m scipy is measured at for each n.
void set_eval_target(const Bench& b, const EvalCase& c, double per_core, Row& r) {
  if (!b.size.scipy_measures(c.n, c.m) || b.size.scipy_measures(c.n, c.m * 10)) return;
  if (c.kernel == Kernel::Paper) {
    r.target = "<= 1 ns per pair per core, >= 10x scipy";
    r.met =
        per_core <= 1.0 && std::isfinite(r.scipy) && r.scipy / r.ours >= 10.0 ? "met" : "missed";
  }
  if (c.kernel == Kernel::Biharmonic) {
    r.target = "<= 0.6 ns per pair per core";
    r.met = per_core <= 0.6 ? "met" : "missed";
  }
}

// One batch evaluation row; `seconds` gets workspan's median time of the whole batch.
Row eval_row(Bench& b, const EvalCase& c, double& seconds) {
  const auto& [kernel, n, m] = c;
  const auto& [S, T] = b.landmarks(n);
  FitOptions eo;
  eo.kernel = kernel;
  const ThinPlateSpline g = workspan::fit_tps(S, T, eo);
  const Eigen::MatrixX3d& Q = b.eval_queries[m];
  Eigen::MatrixX3d out;
  const double pairs = static_cast<double>(n) * static_cast<double>(m);
  const double t = time_median([&] { out = g.evaluate(Q); }, pairs >= 1e9 ? 1 : 3, 0.3);
  seconds = t;
  Row r;
  r.group = "eval";
  r.name = std::string(workspan::kernel_name(kernel)) + " / batch";
  r.n = n;
  r.m = m;
  r.unit = "ns per pair";
  r.ours = 1e9 * t / pairs;
  const double per_core = r.ours * b.threads;
  r.note = "workspan on " + std::to_string(b.threads) + " threads: " + fmt(per_core) +
           " ns per pair per core, " + fmt(t) + " s";
  if (const auto id = b.scipy_eval_id.find(eval_key(kernel, n, m)); id != b.scipy_eval_id.end()) {
    if (const auto res = b.scipy.result(id->second)) {
      r.scipy = 1e9 * (*res)["eval_s"].get<double>() / pairs;
      r.scipy_agree =
          agreement(out, read_f64(b.tmp / ("scipy-eval-" + eval_key(kernel, n, m) + ".f64")));
    }
  }
  set_eval_target(b, c, per_core, r);
  if (kernel == Kernel::Paper && n <= b.size.vtk_fit_max && pairs <= b.size.vtk_max_pairs) {
    VtkSpline v(S, T, Kernel::Paper);
    Eigen::MatrixX3d vo;
    const double tv = time_median([&] { vo = v.evaluate(Q); }, 1, 0.2, 3);
    r.vtk = 1e9 * tv / pairs;
    r.vtk_agree = agreement(out, vo);
  }
  return r;
}

// The paper kernel's n = 100, m = 10^6 row again as the whole batch's time in seconds.
Row eval_total_row(const Bench& b, const Row& r, double seconds) {
  const double pairs = static_cast<double>(r.n) * static_cast<double>(r.m);
  Row total = r;
  total.unit = "s";
  total.ours = seconds;
  total.scipy = std::isfinite(r.scipy) ? r.scipy * pairs * 1e-9 : kNaN;
  total.vtk = std::isfinite(r.vtk) ? r.vtk * pairs * 1e-9 : kNaN;
  total.target = "well under 0.2 s on 2 cores";
  total.met = seconds < 0.2 ? "met" : "missed";
  total.note = "workspan on " + std::to_string(b.threads) + " threads";
  return total;
}

void bench_batch_eval(Bench& b) {
  std::cerr << "workspan_bench_spline: evaluation...\n";
  for (const EvalCase& c : b.eval_cases) {
    double seconds = 0.0;
    const Row r = eval_row(b, c, seconds);
    b.add(r);
    if (c.kernel == Kernel::Paper && c.n == 100 && c.m == 1000000)
      b.rows.push_back(eval_total_row(b, r, seconds));
  }
}

// The sparse evaluator of a large Wendland spline (its dense evaluate visits every centre).
void bench_sparse_eval(Bench& b) {
  const long n = b.size.quick ? 500 : 100000;
  const long m = b.size.quick ? 10000 : 1000000;
  const Eigen::MatrixX3d S = boundary_landmarks(n, 7);
  const Eigen::MatrixX3d T = warp(S);
  FitOptions o;
  o.kernel = Kernel::Wendland;
  o.support = wendland_support(n);
  const auto g = workspan::fit_wendland_sparse(S, T, o);
  const workspan::SparseSplineEvaluator fast(g);
  const Eigen::MatrixX3d Q = query_points(m, 5);
  Eigen::MatrixX3d out;
  const double t = time_median([&] { out = fast.evaluate(Q); }, 3, 0.3);
  Row r;
  r.group = "eval";
  r.name = "wendland / SparseSplineEvaluator";
  r.n = n;
  r.m = m;
  r.unit = "ns per point";
  r.ours = 1e9 * t / m;
  const Eigen::Index k = std::min<Eigen::Index>(m, 2000);
  r.note = "workspan on " + std::to_string(b.threads) + " threads; vs ThinPlateSpline::evaluate " +
           fmt(agreement(out.topRows(k), g.evaluate(Q.topRows(k))), 2) + " on 2000 points; no peer";
  b.add(r);
}

// ---- One-point latency (the 1 kHz loop): every call timed on its own.

// Seconds of each of `calls` one-point calls of g, and of VTK's transform, at the points of Ql
// in turn.
std::vector<double> time_calls(const ThinPlateSpline& g, const Eigen::MatrixX3d& Ql, long calls) {
  std::vector<double> t(static_cast<std::size_t>(calls));
  Eigen::Vector3d sink = Eigen::Vector3d::Zero();
  for (long c = 0; c < calls; ++c) {
    const Eigen::Vector3d x = Ql.row(c % Ql.rows()).transpose();
    const auto t0 = Clock::now();
    sink += g(x);
    t[static_cast<std::size_t>(c)] = seconds_between(t0, Clock::now());
  }
  if (!sink.allFinite()) std::cerr << "non-finite spline value\n";
  return t;
}

std::vector<double> time_calls(VtkSpline& v, const Eigen::MatrixX3d& Ql, long calls) {
  std::vector<double> t(static_cast<std::size_t>(calls));
  double sink = 0.0;
  for (long c = 0; c < calls; ++c) {
    const double in[3] = {Ql(c % Ql.rows(), 0), Ql(c % Ql.rows(), 1), Ql(c % Ql.rows(), 2)};
    double o[3];
    const auto t0 = Clock::now();
    v.t->TransformPoint(in, o);
    t[static_cast<std::size_t>(c)] = seconds_between(t0, Clock::now());
    sink += o[0];
  }
  if (!std::isfinite(sink)) std::cerr << "non-finite VTK value\n";
  return t;
}

void latency_rows(Bench& b, long n) {
  const auto& [S, T] = b.landmarks(n);
  const ThinPlateSpline g = workspan::fit_tps(S, T, {});
  std::vector<double> t = time_calls(g, b.Ql, b.size.latency_calls);
  std::vector<double> ts, tv;
  if (const auto id = b.scipy_latency_id.find(n); id != b.scipy_latency_id.end())
    if (const auto res = b.scipy.result(id->second))
      ts = (*res)["latency_s"].get<std::vector<double>>();
  if (n <= b.size.vtk_fit_max) {
    VtkSpline v(S, T, Kernel::Paper);
    tv = time_calls(v, b.Ql, b.size.latency_calls);
  }
  for (const double p : {50.0, 99.0, 99.9}) {
    Row r;
    r.group = "latency";
    r.name = "paper / one point, p" + fmt(p);
    r.n = n;
    r.m = 1;
    r.unit = "us";
    r.ours = 1e6 * percentile(t, p);
    r.scipy = ts.empty() ? kNaN : 1e6 * percentile(ts, p);
    r.vtk = tv.empty() ? kNaN : 1e6 * percentile(tv, p);
    r.note = std::to_string(b.size.latency_calls) + " calls (scipy " +
             (ts.empty() ? std::string("-") : std::to_string(ts.size())) + ")";
    if (n == 100 && p == 99.0) {
      r.target = "<= 0.3 us";  // issue 11
      r.met = r.ours <= 0.3 ? "met" : "missed";
    }
    b.add(r);
  }
}

void bench_latency(Bench& b) {
  std::cerr << "workspan_bench_spline: latency...\n";
  b.notes.push_back(
      "latency rows time each call on its own with std::chrono::steady_clock "
      "(its own overhead, p50 " +
      fmt(1e9 * bench::clock_overhead()) +
      " ns, is included); scipy times each call with time.perf_counter.");
  for (long n : b.size.latency_n) latency_rows(b, n);
}

// ---- Jacobian cost: one call, and a batch.

// Largest relative difference between workspan's and VTK's Jacobians at the points of Q.
double jacobian_agreement(const ThinPlateSpline& g, VtkSpline& v, const Eigen::MatrixX3d& Q) {
  Eigen::MatrixXd ours(Q.rows(), 9), theirs(Q.rows(), 9);
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const Eigen::Matrix3d J = g.jacobian(Q.row(i).transpose());
    const double in[3] = {Q(i, 0), Q(i, 1), Q(i, 2)};
    double o[3], d[3][3];
    v.t->InternalTransformDerivative(in, o, d);
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) {
        ours(i, 3 * a + c) = J(a, c);
        theirs(i, 3 * a + c) = d[a][c];
      }
  }
  return agreement(ours, theirs);
}

// One call of g.jacobian at a time, against VTK's InternalTransformDerivative.
Row jacobian_call_row(Bench& b, const ThinPlateSpline& g, long n) {
  const auto& [S, T] = b.landmarks(n);
  const Eigen::MatrixX3d& Ql = b.Ql;
  const long calls = b.size.quick ? 2000 : 100000;
  Eigen::Matrix3d sink = Eigen::Matrix3d::Zero();
  const double t = time_median(
      [&] {
        for (long c = 0; c < calls; ++c) sink += g.jacobian(Ql.row(c % Ql.rows()).transpose());
      },
      3, 0.2);
  Row r;
  r.group = "jacobian";
  r.name = "paper / one point";
  r.n = n;
  r.m = 1;
  r.unit = "us per call";
  r.ours = 1e6 * t / calls;
  r.note = "scipy has no Jacobian";
  if (n <= b.size.vtk_fit_max) {
    VtkSpline v(S, T, Kernel::Paper);
    r.vtk_agree = jacobian_agreement(g, v, Ql);
    const double tv = time_median(
        [&] {
          for (long c = 0; c < calls; ++c) {
            const double in[3] = {Ql(c % Ql.rows(), 0), Ql(c % Ql.rows(), 1), Ql(c % Ql.rows(), 2)};
            double o[3], d[3][3];
            v.t->InternalTransformDerivative(in, o, d);
            sink(0, 0) += d[0][0];
          }
        },
        1, 0.2, 5);
    r.vtk = 1e6 * tv / calls;
  }
  if (!sink.allFinite()) std::cerr << "non-finite Jacobian\n";
  return r;
}

// g.evaluate_jacobians on a batch of points (no peer has one).
Row jacobian_batch_row(const Bench& b, const ThinPlateSpline& g, const Row& one_point) {
  Row r = one_point;
  r.name = "paper / batch of points";
  r.m = b.size.quick ? 1000 : 100000;
  const Eigen::MatrixX3d Q = query_points(r.m, 3);
  Eigen::MatrixXd J;
  r.ours = 1e6 * time_median([&] { J = g.evaluate_jacobians(Q); }, 3, 0.2) / r.m;
  r.unit = "us per point";
  r.vtk = kNaN;
  r.vtk_agree = kNaN;
  r.note = "workspan on " + std::to_string(b.threads) + " threads; no peer batch";
  return r;
}

void jacobian_rows(Bench& b, long n) {
  const auto& [S, T] = b.landmarks(n);
  const ThinPlateSpline g = workspan::fit_tps(S, T, {});
  const Row r = jacobian_call_row(b, g, n);
  b.add(r);
  b.add(jacobian_batch_row(b, g, r));
}

void bench_jacobians(Bench& b) {
  std::cerr << "workspan_bench_spline: Jacobians...\n";
  for (long n : b.size.latency_n) jacobian_rows(b, n);
}

// ---- Header, notes and output.

// scipy's version and BLAS, as the peer reported them.
bench::Header scipy_header(const ScipyPeer& scipy) {
  if (!scipy.available || scipy.info.is_null()) return {};
  const auto& blas = scipy.info["blas"];
  std::string b =
      blas.contains("openblas_config") ? blas["openblas_config"].get<std::string>() : "";
  if (blas.contains("openblas_core")) b += ", core " + blas["openblas_core"].get<std::string>();
  if (blas.contains("threads")) b += ", " + std::to_string(blas["threads"].get<int>()) + " threads";
  if (b.empty()) b = blas["libraries"].dump();
  return {{"scipy", scipy.info["scipy"].get<std::string>() + " (numpy " +
                        scipy.info["numpy"].get<std::string>() + ")"},
          {"scipy's BLAS", b}};
}

bench::Header header(const Bench& b, const Config& cfg, const std::string& load_before) {
  bench::Header h = {
      {"command", std::string("workspan_bench_spline") + (cfg.quick ? " --quick" : "") + " --out " +
                      cfg.out.string()},
      {"date", bench::utc_now()},
      {"machine", bench::cpu_model() + ", " + std::to_string(b.threads) + " hardware threads"},
      {"load average (1, 5, 15 min) at start", load_before + "; at end " + bench::load_average()},
      {"compiler", bench::compiler()},
      {"build type", bench::build_type()},
      {"VTK", std::string(VTK_VERSION)},
  };
  for (auto& lines : {bench::runtime_header(), scipy_header(b.scipy)})
    h.insert(h.end(), lines.begin(), lines.end());
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  h.emplace_back("OPENBLAS_CORETYPE", coretype ? coretype : "(unset)");
  return h;
}

void add_caps_note(Bench& b) {
  const Sizes& z = b.size;
  b.notes.push_back("VTK fits capped at n <= " + std::to_string(z.vtk_fit_max) +
                    " (vtkThinPlateSplineTransform takes ~26 s at n = 1000 here); VTK evaluation "
                    "rows capped at " +
                    fmt(z.vtk_max_pairs) + " point-landmark pairs, scipy rows at " +
                    fmt(z.scipy_max_pairs) + "; LU fits up to n = " + std::to_string(z.lu_max) +
                    ".");
}

void add_reading_notes(Bench& b) {
  b.notes.push_back(
      "ratio columns are peer / workspan (above 1: workspan is faster); diff columns "
      "are max |workspan - peer| / max |peer| over common query points (1000 points "
      "in the landmarks' box for fits, all m points for evaluation).");
  b.notes.push_back(
      "landmarks: n points on an ellipsoid (semi-axes 0.19, 0.13, 0.095 m), mapped by "
      "a smooth nonlinear warp; Wendland support set for ~40 neighbours per landmark.");
  b.notes.push_back(
      "scipy's thin_plate_spline (r^2 ln r) and VTK's R2LogR give the same interpolant "
      "as the paper kernel r^2 ln r^2; the biharmonic rows use scipy's linear (-r) and "
      "VTK's R.");
}

int run(const Config& cfg) {
  workspan::simd::select_target_from_environment();
  if (!fs::is_directory(cfg.out)) fs::create_directories(cfg.out);
  workspan::OutputTransaction tx;
  const fs::path csv_path = tx.stage(cfg.out / "spline.csv");
  const fs::path md_path = tx.stage(cfg.out / "spline.md");
  Bench b(cfg.quick);
  const std::string load_before = bench::load_average();
  add_caps_note(b);

  check_scipy(b);
  plan_scipy_fits(b);
  plan_eval_cases(b);
  plan_scipy_latency(b);
  run_scipy(b);

  bench_dense_fits(b);
  bench_sparse_fits(b);
  bench_batch_eval(b);
  bench_sparse_eval(b);
  bench_latency(b);
  bench_jacobians(b);

  add_reading_notes(b);
  write_csv(csv_path, b.rows);
  write_md(md_path, b.rows, header(b, cfg, load_before), b.notes);
  tx.commit();
  std::cerr << "workspan_bench_spline: wrote " << (cfg.out / "spline.csv").string() << " and "
            << (cfg.out / "spline.md").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  std::optional<long> child;
  if (!bench::Args("workspan_bench_spline")
           .flag("--quick", cfg.quick)
           .option("--out", "DIR", cfg.out)
           .hidden_option("--child-wendland", [&](const std::string& n) { child = std::stol(n); })
           .parse(argc, argv))
    return 2;
  if (child) return child_wendland(*child);
  try {
    return run(cfg);
  } catch (const std::exception& e) {
    std::cerr << "workspan_bench_spline: error: " << e.what() << "\n";
    return 1;
  }
}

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
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "common/threads.h"
#include "tps/simd.h"
#include "tps/sparse/sparse_evaluator.h"
#include "tps/sparse/wendland_fit.h"
#include "tps/spline.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using workspan::FitOptions;
using workspan::format_g;
using workspan::Kernel;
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

void write_f64(const fs::path& path, const Eigen::MatrixX3d& P) {
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> R = P;
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(R.data()), static_cast<std::streamsize>(R.size() * 8));
  if (!f) throw workspan::InputError("cannot write " + path.string());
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

// Median wall time of f over at least `min_repeats` runs and until ~`budget` seconds passed.
double time_median(const std::function<void()>& f, int min_repeats, double budget,
                   int max_repeats = 25) {
  std::vector<double> t;
  double total = 0.0;
  while (static_cast<int>(t.size()) < max_repeats &&
         (static_cast<int>(t.size()) < min_repeats || total < budget)) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    total += t.back();
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size()))) - 1;
  return v[std::min(k, v.size() - 1)];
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
  std::ofstream f(path);
  f << "group,case,n,m,unit,workspan,scipy,scipy_over_workspan,scipy_max_rel_diff,vtk,"
       "vtk_over_workspan,vtk_max_rel_diff,target,met,note\n";
  const auto q = [](const std::string& s) { return "\"" + s + "\""; };
  for (const Row& r : rows) {
    f << r.group << "," << q(r.name) << "," << r.n << "," << r.m << "," << q(r.unit) << ","
      << fmt(r.ours, 6) << "," << fmt(r.scipy, 6) << "," << ratio(r.scipy, r.ours) << ","
      << fmt(r.scipy_agree, 2) << "," << fmt(r.vtk, 6) << "," << ratio(r.vtk, r.ours) << ","
      << fmt(r.vtk_agree, 2) << "," << q(r.target) << "," << r.met << "," << q(r.note) << "\n";
  }
  if (!f) throw workspan::InputError("cannot write " + path.string());
}

void write_md(const fs::path& path, const std::vector<Row>& rows,
              const std::vector<std::pair<std::string, std::string>>& header,
              const std::vector<std::string>& notes) {
  std::ofstream f(path);
  f << "# Spline benchmark\n\n";
  for (const auto& [k, v] : header) f << "- " << k << ": " << v << "\n";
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
  if (!f) throw workspan::InputError("cannot write " + path.string());
}

// ---------------------------------------------------------------------------------------
// Machine description.

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      return c == std::string::npos ? line : line.substr(c + 2);
    }
  }
  return "unknown";
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

// ---------------------------------------------------------------------------------------
// The sparse Wendland fit in a child process, so its peak RSS is its own.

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
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const workspan::SparseSplineEvaluator fast(g);
    const double res = (fast.evaluate(S) - T).cwiseAbs().maxCoeff() / T.cwiseAbs().maxCoeff();
    std::printf("%.17g %.17g %.17g\n", seconds, peak_rss_bytes(), res);
    return 0;
  } catch (const std::exception& e) {
    std::printf("error %s\n", e.what());
    return 1;
  }
}

SparseRun run_child_wendland(long n, const fs::path& tmp) {
  SparseRun r;
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path out = tmp / ("child-" + std::to_string(n) + ".txt");
  const std::string cmd = "'" + self.string() + "' --child-wendland " + std::to_string(n) + " > '" +
                          out.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream f(out);
  std::string first;
  std::getline(f, first);
  std::istringstream s(first);
  if (rc == 0 && (s >> r.seconds >> r.rss_bytes >> r.max_rel_residual)) {
    r.ok = true;
  } else {
    r.error = first.empty() ? "child exited with " + std::to_string(rc) : first;
  }
  return r;
}

// ---------------------------------------------------------------------------------------
// The scipy peer: one process runs every task (one import), before any of our timing.

struct ScipyPeer {
  bool available = false;
  std::string note;
  nlohmann::json info;
  std::map<std::string, nlohmann::json> results;
  std::vector<nlohmann::json> tasks;
  fs::path dir;

  // Adds a task and returns its id; the files it needs must already be written in dir.
  std::string add(nlohmann::json task) {
    std::string id = "t";
    id += std::to_string(tasks.size());  // not "t" + ...: GCC 12 -Wrestrict false positive
    task["id"] = id;
    tasks.push_back(std::move(task));
    return id;
  }
  void run() {
    if (!available || tasks.empty()) return;
    nlohmann::json job;
    job["tasks"] = tasks;
    const fs::path job_path = dir / "scipy-job.json", result_path = dir / "scipy-result.json";
    std::ofstream(job_path) << job.dump();
    const std::string cmd = std::string("/usr/bin/python3 '") + WORKSPAN_SCIPY_PEER + "' '" +
                            job_path.string() + "' '" + result_path.string() + "'";
    if (std::system(cmd.c_str()) != 0) {
      available = false;
      note = "scipy peer failed (" + cmd + "); its columns are empty";
      return;
    }
    std::ifstream f(result_path);
    info = nlohmann::json::parse(f);
    for (const auto& r : info["results"]) results[r["id"].get<std::string>()] = r;
  }
  std::optional<nlohmann::json> result(const std::string& id) const {
    const auto it = results.find(id);
    if (it == results.end()) return std::nullopt;
    return it->second;
  }
};

const char* scipy_kernel(Kernel k) {
  return k == Kernel::Biharmonic ? "linear" : "thin_plate_spline";
}

struct Config {
  bool quick = false;
  fs::path out = "results/bench";
};

std::string solver_name(Solver s) {
  return s == Solver::NullSpace ? "null-space" : "LU";
}

int run(const Config& cfg) {
  workspan::simd::select_target_from_environment();
  const bool quick = cfg.quick;
  const unsigned threads = static_cast<unsigned>(workspan::thread_count());
  if (!fs::is_directory(cfg.out)) fs::create_directories(cfg.out);
  workspan::OutputTransaction tx;
  const fs::path csv_path = tx.stage(cfg.out / "spline.csv");
  const fs::path md_path = tx.stage(cfg.out / "spline.md");
  const fs::path tmp =
      fs::temp_directory_path() / ("workspan-bench-spline-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{tmp};

  std::vector<std::string> notes;
  const std::string load_before = load_average();

  // Sizes. VTK solves its landmark system with a slow general routine (~26 s at n = 1000 on
  // this machine), so its fit is capped; scipy's rows are capped by total work so the run
  // stays within minutes. Caps limit sizes only: every peer runs with its defaults.
  const std::vector<long> fit_sizes =
      quick ? std::vector<long>{10, 50} : std::vector<long>{10, 100, 1000, 2000, 4000, 8000};
  const long lu_max = quick ? 50 : 4000;
  const long vtk_fit_max = quick ? 50 : 500;
  const std::vector<long> sparse_sizes =
      quick ? std::vector<long>{500} : std::vector<long>{1000, 10000, 30000, 100000};
  const std::vector<long> eval_n = quick ? std::vector<long>{20} : std::vector<long>{100, 1000};
  const long eval_m_max_pairs = quick ? 20000 : 1000000000;  // ours: up to m = 10^7 at n = 100
  const double scipy_max_pairs = quick ? 2e4 : 1e8;
  const double vtk_max_pairs = quick ? 2e4 : 2e7;
  const std::vector<long> latency_n = quick ? std::vector<long>{20} : std::vector<long>{100, 1000};
  const long latency_calls = quick ? 2000 : 200000;
  const long scipy_latency_calls = quick ? 50 : 3000;
  const Eigen::Index agree_m = quick ? 50 : 1000;
  notes.push_back("VTK fits capped at n <= " + std::to_string(vtk_fit_max) +
                  " (vtkThinPlateSplineTransform takes ~26 s at n = 1000 here); VTK evaluation "
                  "rows capped at " +
                  fmt(vtk_max_pairs) + " point-landmark pairs, scipy rows at " +
                  fmt(scipy_max_pairs) + "; LU fits up to n = " + std::to_string(lu_max) + ".");

  // scipy present? (The quick run must not fail on a machine without it.)
  ScipyPeer scipy;
  scipy.dir = tmp;
  scipy.available = std::system("/usr/bin/python3 -c 'import scipy' > /dev/null 2>&1") == 0;
  if (!scipy.available) {
    scipy.note =
        "scipy peer skipped: /usr/bin/python3 cannot import scipy (apt install python3-scipy)";
    notes.push_back(scipy.note);
  }

  // ---- Data and scipy tasks.
  const Eigen::MatrixX3d Qa = query_points(agree_m, 99);  // agreement queries
  write_f64(tmp / "qa.f64", Qa);
  std::map<long, std::pair<Eigen::MatrixX3d, Eigen::MatrixX3d>> sets;
  const auto landmarks = [&](long n) -> const std::pair<Eigen::MatrixX3d, Eigen::MatrixX3d>& {
    auto it = sets.find(n);
    if (it == sets.end()) {
      Eigen::MatrixX3d S = boundary_landmarks(n, 7);
      Eigen::MatrixX3d T = warp(S);
      write_f64(tmp / ("s" + std::to_string(n) + ".f64"), S);
      write_f64(tmp / ("t" + std::to_string(n) + ".f64"), T);
      it = sets.emplace(n, std::make_pair(std::move(S), std::move(T))).first;
    }
    return it->second;
  };
  const auto base_task = [&](long n, Kernel k) {
    landmarks(n);
    nlohmann::json t;
    t["source"] = (tmp / ("s" + std::to_string(n) + ".f64")).string();
    t["target"] = (tmp / ("t" + std::to_string(n) + ".f64")).string();
    t["kernel"] = scipy_kernel(k);
    return t;
  };
  std::map<std::string, std::string> scipy_fit_id;  // "kernel/n" -> task id
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    for (long n : fit_sizes) {
      auto t = base_task(n, k);
      t["kind"] = "fit";
      t["repeats"] = n <= 1000 ? 5 : (n <= 2000 ? 3 : 1);
      t["query"] = (tmp / "qa.f64").string();
      const std::string key = std::string(workspan::kernel_name(k)) + "/" + std::to_string(n);
      t["out"] = (tmp / ("scipy-fit-" + key.substr(0, key.find('/')) + std::to_string(n) + ".f64"))
                     .string();
      scipy_fit_id[key] = scipy.add(t);
    }
  }
  // Evaluation sizes m = 10^3 .. 10^7 (capped by eval_m_max_pairs for our own rows).
  // The biharmonic kernel (a square root, no logarithm) at the sizes scipy is measured at.
  struct EvalCase {
    Kernel kernel;
    long n, m;
  };
  std::vector<EvalCase> eval_cases;
  for (long n : eval_n)
    for (long m = quick ? 100 : 1000; m <= 10000000 && n * m <= eval_m_max_pairs; m *= 10)
      eval_cases.push_back({Kernel::Paper, n, m});
  for (long n : eval_n)
    for (long m = quick ? 100 : 100000; m <= 1000000 && n * m <= eval_m_max_pairs; m *= 10)
      if (static_cast<double>(n) * static_cast<double>(m) <= scipy_max_pairs)
        eval_cases.push_back({Kernel::Biharmonic, n, m});
  const auto eval_key = [](Kernel k, long n, long m) {
    return std::string(workspan::kernel_name(k)) + "-" + std::to_string(n) + "-" +
           std::to_string(m);
  };
  std::map<std::string, std::string> scipy_eval_id;
  std::map<long, Eigen::MatrixX3d> eval_queries;  // m -> m query points
  for (const auto& [kernel, n, m] : eval_cases) {
    if (!eval_queries.count(m)) eval_queries[m] = query_points(m, 5);
    if (static_cast<double>(n) * static_cast<double>(m) > scipy_max_pairs) continue;
    const fs::path qp = tmp / ("q" + std::to_string(m) + ".f64");
    if (!fs::exists(qp)) write_f64(qp, eval_queries[m]);
    auto t = base_task(n, kernel);
    t["kind"] = "eval";
    t["repeats"] = static_cast<double>(n) * static_cast<double>(m) <= 1e7 ? 3 : 1;
    t["query"] = qp.string();
    t["out"] = (tmp / ("scipy-eval-" + eval_key(kernel, n, m) + ".f64")).string();
    scipy_eval_id[eval_key(kernel, n, m)] = scipy.add(t);
  }
  const Eigen::MatrixX3d Ql = query_points(1000, 17);  // latency and Jacobian queries
  write_f64(tmp / "ql.f64", Ql);
  std::map<long, std::string> scipy_latency_id;
  for (long n : latency_n) {
    auto t = base_task(n, Kernel::Paper);
    t["kind"] = "latency";
    t["calls"] = scipy_latency_calls;
    t["query"] = (tmp / "ql.f64").string();
    scipy_latency_id[n] = scipy.add(t);
  }
  std::cerr << "workspan_bench_spline: running the scipy peer (" << scipy.tasks.size()
            << " tasks)...\n";
  scipy.run();
  if (!scipy.available && !scipy.note.empty() &&
      std::find(notes.begin(), notes.end(), scipy.note) == notes.end())
    notes.push_back(scipy.note);

  std::vector<Row> rows;
  const auto flush_progress = [&](const Row& r) {
    std::cerr << "  " << r.group << " " << r.name << " n=" << r.n << " m=" << r.m << ": "
              << fmt(r.ours) << " " << r.unit << "\n";
  };

  // ---- Fit time against n, each dense kernel and solver.
  std::cerr << "workspan_bench_spline: fits...\n";
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic, Kernel::Wendland}) {
    for (Solver solver : {Solver::NullSpace, Solver::LU}) {
      double previous_ms = 0.0;
      for (long n : fit_sizes) {
        if (solver == Solver::LU && n > lu_max) continue;
        // O(n^3): a fit that took over 25 s predicts minutes for the next size.
        if (previous_ms > 25e3) {
          notes.push_back(std::string(workspan::kernel_name(k)) + " / " + solver_name(solver) +
                          ": n = " + std::to_string(n) + " skipped, the previous size took " +
                          fmt(previous_ms / 1e3) + " s");
          continue;
        }
        const auto& [S, T] = landmarks(n);
        FitOptions o;
        o.kernel = k;
        o.solver = solver;
        o.support = wendland_support(n);
        Row r;
        r.group = "fit";
        r.name = std::string(workspan::kernel_name(k)) + " / dense " + solver_name(solver);
        r.n = n;
        r.unit = "ms";
        std::optional<ThinPlateSpline> g;
        try {
          r.ours = 1e3 * time_median([&] { g = workspan::fit_tps(S, T, o); }, n >= 4000 ? 1 : 3,
                                     n >= 2000 ? 0.0 : 0.3);
        } catch (const std::exception& e) {
          r.note = std::string("fit failed: ") + e.what();
          rows.push_back(r);
          continue;
        }
        previous_ms = r.ours;
        const Eigen::MatrixX3d ours = g->evaluate(Qa);
        if (k != Kernel::Wendland) {
          const std::string key = std::string(workspan::kernel_name(k)) + "/" + std::to_string(n);
          if (const auto res = scipy.result(scipy_fit_id[key])) {
            r.scipy = 1e3 * (*res)["fit_s"].get<double>();
            r.scipy_agree = agreement(
                ours, read_f64(tmp / ("scipy-fit-" + std::string(workspan::kernel_name(k)) +
                                      std::to_string(n) + ".f64")));
          }
          if (n <= vtk_fit_max) {
            std::optional<VtkSpline> v;
            r.vtk = 1e3 * time_median([&] { v.emplace(S, T, k); }, 1, n <= 100 ? 0.2 : 0.0, 5);
            r.vtk_agree = agreement(ours, v->evaluate(Qa));
          }
        } else {
          r.note = "no scipy/VTK Wendland kernel";
        }
        if (k == Kernel::Paper && solver == Solver::NullSpace && n >= 1000 && n <= 4000) {
          r.target = ">= 3x scipy";  // issue 11
          r.met = std::isfinite(r.scipy) ? (r.scipy / r.ours >= 3.0 ? "met" : "missed") : "";
        }
        flush_progress(r);
        rows.push_back(r);
      }
    }
  }

  // ---- Sparse Wendland fit (CHOLMOD) against n, each in a child process for its peak RSS;
  // agreement with the dense Wendland fit where that fits in memory.
  for (long n : sparse_sizes) {
    Row r;
    r.group = "fit";
    r.name = "wendland / sparse CHOLMOD";
    r.n = n;
    r.unit = "ms";
    const SparseRun run = run_child_wendland(n, tmp);
    if (!run.ok) {
      r.note = "failed: " + run.error;
    } else {
      r.ours = 1e3 * run.seconds;
      r.note = "support " + fmt(wendland_support(n)) + " m (~40 neighbours); peak RSS " +
               fmt(run.rss_bytes / 1e9) + " GB; max residual " + fmt(run.max_rel_residual, 2);
      if (n <= 4000) {
        const auto& [S, T] = landmarks(n);
        FitOptions o;
        o.kernel = Kernel::Wendland;
        o.support = wendland_support(n);
        const auto sparse = workspan::fit_wendland_sparse(S, T, o);
        const auto dense = workspan::fit_tps(S, T, o);
        r.note += "; vs dense fit " + fmt(agreement(sparse.evaluate(Qa), dense.evaluate(Qa)), 2);
      }
      if (n == 100000) {
        r.target = "< 30 s and < 4 GB";
        r.met = run.seconds < 30.0 && run.rss_bytes < 4e9 ? "met" : "missed";
      }
    }
    r.note += r.note.empty() ? "no scipy/VTK Wendland kernel" : "; no scipy/VTK Wendland kernel";
    flush_progress(r);
    rows.push_back(r);
  }

  // ---- Evaluation throughput against m and n (paper and biharmonic kernels, all threads).
  std::cerr << "workspan_bench_spline: evaluation...\n";
  for (const auto& [kernel, n, m] : eval_cases) {
    const auto& [S, T] = landmarks(n);
    FitOptions eo;
    eo.kernel = kernel;
    const ThinPlateSpline g = workspan::fit_tps(S, T, eo);
    const Eigen::MatrixX3d& Q = eval_queries[m];
    Eigen::MatrixX3d out;
    const double pairs = static_cast<double>(n) * static_cast<double>(m);
    const double t = time_median([&] { out = g.evaluate(Q); }, pairs >= 1e9 ? 1 : 3, 0.3);
    Row r;
    r.group = "eval";
    r.name = std::string(workspan::kernel_name(kernel)) + " / batch";
    r.n = n;
    r.m = m;
    r.unit = "ns per pair";
    r.ours = 1e9 * t / pairs;
    const double per_core = r.ours * threads;
    r.note = "workspan on " + std::to_string(threads) + " threads: " + fmt(per_core) +
             " ns per pair per core, " + fmt(t) + " s";
    if (const auto id = scipy_eval_id.find(eval_key(kernel, n, m)); id != scipy_eval_id.end()) {
      if (const auto res = scipy.result(id->second)) {
        r.scipy = 1e9 * (*res)["eval_s"].get<double>() / pairs;
        r.scipy_agree =
            agreement(out, read_f64(tmp / ("scipy-eval-" + eval_key(kernel, n, m) + ".f64")));
      }
    }
    // Issue 11's targets, on the largest m scipy is measured at for each n.
    const bool largest_scipy_m =
        static_cast<double>(n) * static_cast<double>(m) <= scipy_max_pairs &&
        static_cast<double>(n) * static_cast<double>(m * 10) > scipy_max_pairs;
    if (largest_scipy_m && kernel == Kernel::Paper) {
      r.target = "<= 1 ns per pair per core, >= 10x scipy";
      r.met =
          per_core <= 1.0 && std::isfinite(r.scipy) && r.scipy / r.ours >= 10.0 ? "met" : "missed";
    }
    if (largest_scipy_m && kernel == Kernel::Biharmonic) {
      r.target = "<= 0.6 ns per pair per core";
      r.met = per_core <= 0.6 ? "met" : "missed";
    }
    if (kernel == Kernel::Paper && n <= vtk_fit_max && pairs <= vtk_max_pairs) {
      VtkSpline v(S, T, Kernel::Paper);
      Eigen::MatrixX3d vo;
      const double tv = time_median([&] { vo = v.evaluate(Q); }, 1, 0.2, 3);
      r.vtk = 1e9 * tv / pairs;
      r.vtk_agree = agreement(out, vo);
    }
    if (kernel == Kernel::Paper && n == 100 && m == 1000000) {
      flush_progress(r);
      rows.push_back(r);
      Row total = r;
      total.unit = "s";
      total.ours = t;
      total.scipy = std::isfinite(r.scipy) ? r.scipy * pairs * 1e-9 : kNaN;
      total.vtk = std::isfinite(r.vtk) ? r.vtk * pairs * 1e-9 : kNaN;
      total.target = "well under 0.2 s on 2 cores";
      total.met = t < 0.2 ? "met" : "missed";
      total.note = "workspan on " + std::to_string(threads) + " threads";
      rows.push_back(total);
      continue;
    }
    flush_progress(r);
    rows.push_back(r);
  }
  // The sparse evaluator of a large Wendland spline (its dense evaluate visits every centre).
  {
    const long n = quick ? 500 : 100000;
    const long m = quick ? 10000 : 1000000;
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
    r.note = "workspan on " + std::to_string(threads) + " threads; vs ThinPlateSpline::evaluate " +
             fmt(agreement(out.topRows(k), g.evaluate(Q.topRows(k))), 2) +
             " on 2000 points; no peer";
    flush_progress(r);
    rows.push_back(r);
  }

  // ---- One-point latency (the 1 kHz loop): every call timed on its own.
  std::cerr << "workspan_bench_spline: latency...\n";
  double clock_overhead = 0.0;
  {
    std::vector<double> t(10000);
    for (auto& v : t) {
      const auto t0 = Clock::now();
      const auto t1 = Clock::now();
      v = std::chrono::duration<double>(t1 - t0).count();
    }
    clock_overhead = percentile(t, 50);
  }
  notes.push_back(
      "latency rows time each call on its own with std::chrono::steady_clock "
      "(its own overhead, p50 " +
      fmt(1e9 * clock_overhead) +
      " ns, is included); scipy times each call with time.perf_counter.");
  for (long n : latency_n) {
    const auto& [S, T] = landmarks(n);
    const ThinPlateSpline g = workspan::fit_tps(S, T, {});
    std::vector<double> t(static_cast<std::size_t>(latency_calls));
    Eigen::Vector3d sink = Eigen::Vector3d::Zero();
    for (long c = 0; c < latency_calls; ++c) {
      const Eigen::Vector3d x = Ql.row(c % Ql.rows()).transpose();
      const auto t0 = Clock::now();
      sink += g(x);
      t[static_cast<std::size_t>(c)] = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    if (!sink.allFinite()) std::cerr << "non-finite spline value\n";
    std::vector<double> ts, tv;
    if (const auto id = scipy_latency_id.find(n); id != scipy_latency_id.end())
      if (const auto res = scipy.result(id->second))
        ts = (*res)["latency_s"].get<std::vector<double>>();
    if (n <= vtk_fit_max) {
      VtkSpline v(S, T, Kernel::Paper);
      tv.resize(static_cast<std::size_t>(latency_calls));
      for (long c = 0; c < latency_calls; ++c) {
        const double in[3] = {Ql(c % Ql.rows(), 0), Ql(c % Ql.rows(), 1), Ql(c % Ql.rows(), 2)};
        double o[3];
        const auto t0 = Clock::now();
        v.t->TransformPoint(in, o);
        tv[static_cast<std::size_t>(c)] = std::chrono::duration<double>(Clock::now() - t0).count();
        sink[0] += o[0];
      }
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
      r.note = std::to_string(latency_calls) + " calls (scipy " +
               (ts.empty() ? std::string("-") : std::to_string(ts.size())) + ")";
      if (n == 100 && p == 99.0) {
        r.target = "<= 0.3 us";  // issue 11
        r.met = r.ours <= 0.3 ? "met" : "missed";
      }
      flush_progress(r);
      rows.push_back(r);
    }
  }

  // ---- Jacobian cost: one call, and a batch.
  std::cerr << "workspan_bench_spline: Jacobians...\n";
  for (long n : latency_n) {
    const auto& [S, T] = landmarks(n);
    const ThinPlateSpline g = workspan::fit_tps(S, T, {});
    const long calls = quick ? 2000 : 100000;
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
    if (n <= vtk_fit_max) {
      VtkSpline v(S, T, Kernel::Paper);
      Eigen::MatrixXd ours(Ql.rows(), 9), theirs(Ql.rows(), 9);
      for (Eigen::Index i = 0; i < Ql.rows(); ++i) {
        const Eigen::Matrix3d J = g.jacobian(Ql.row(i).transpose());
        const double in[3] = {Ql(i, 0), Ql(i, 1), Ql(i, 2)};
        double o[3], d[3][3];
        v.t->InternalTransformDerivative(in, o, d);
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            ours(i, 3 * a + b) = J(a, b);
            theirs(i, 3 * a + b) = d[a][b];
          }
      }
      r.vtk_agree = agreement(ours, theirs);
      const double tv = time_median(
          [&] {
            for (long c = 0; c < calls; ++c) {
              const double in[3] = {Ql(c % Ql.rows(), 0), Ql(c % Ql.rows(), 1),
                                    Ql(c % Ql.rows(), 2)};
              double o[3], d[3][3];
              v.t->InternalTransformDerivative(in, o, d);
              sink(0, 0) += d[0][0];
            }
          },
          1, 0.2, 5);
      r.vtk = 1e6 * tv / calls;
    }
    if (!sink.allFinite()) std::cerr << "non-finite Jacobian\n";
    flush_progress(r);
    rows.push_back(r);

    Row b = r;
    b.name = "paper / batch of points";
    b.m = quick ? 1000 : 100000;
    const Eigen::MatrixX3d Q = query_points(b.m, 3);
    Eigen::MatrixXd J;
    b.ours = 1e6 * time_median([&] { J = g.evaluate_jacobians(Q); }, 3, 0.2) / b.m;
    b.unit = "us per point";
    b.vtk = kNaN;
    b.vtk_agree = kNaN;
    b.note = "workspan on " + std::to_string(threads) + " threads; no peer batch";
    flush_progress(b);
    rows.push_back(b);
  }

  // ---- Header and output.
  std::vector<std::pair<std::string, std::string>> header = {
      {"command", std::string("workspan_bench_spline") + (quick ? " --quick" : "") + " --out " +
                      cfg.out.string()},
      {"date", utc_now()},
      {"machine", cpu_model() + ", " + std::to_string(threads) + " hardware threads"},
      {"load average (1, 5, 15 min) at start", load_before + "; at end " + load_average()},
      {"compiler", WORKSPAN_CXX_COMPILER},
      {"build type", WORKSPAN_BUILD_TYPE},
      {"VTK", std::string(VTK_VERSION)},
      {"workspan's instruction set (chosen at run time; WORKSPAN_SIMD forces a lower one)",
       workspan::simd::describe()},
      {"workspan's LAPACK", workspan::lapack_description()},
  };
  if (scipy.available && !scipy.info.is_null()) {
    header.emplace_back("scipy", scipy.info["scipy"].get<std::string>() + " (numpy " +
                                     scipy.info["numpy"].get<std::string>() + ")");
    const auto& blas = scipy.info["blas"];
    std::string b =
        blas.contains("openblas_config") ? blas["openblas_config"].get<std::string>() : "";
    if (blas.contains("openblas_core")) b += ", core " + blas["openblas_core"].get<std::string>();
    if (blas.contains("threads"))
      b += ", " + std::to_string(blas["threads"].get<int>()) + " threads";
    if (b.empty()) b = blas["libraries"].dump();
    header.emplace_back("scipy's BLAS", b);
  }
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  header.emplace_back("OPENBLAS_CORETYPE", coretype ? coretype : "(unset)");
  notes.push_back(
      "ratio columns are peer / workspan (above 1: workspan is faster); diff columns "
      "are max |workspan - peer| / max |peer| over common query points (1000 points "
      "in the landmarks' box for fits, all m points for evaluation).");
  notes.push_back(
      "landmarks: n points on an ellipsoid (semi-axes 0.19, 0.13, 0.095 m), mapped by "
      "a smooth nonlinear warp; Wendland support set for ~40 neighbours per landmark.");
  notes.push_back(
      "scipy's thin_plate_spline (r^2 ln r) and VTK's R2LogR give the same interpolant "
      "as the paper kernel r^2 ln r^2; the biharmonic rows use scipy's linear (-r) and "
      "VTK's R.");
  write_csv(csv_path, rows);
  write_md(md_path, rows, header, notes);
  tx.commit();
  std::cerr << "workspan_bench_spline: wrote " << (cfg.out / "spline.csv").string() << " and "
            << (cfg.out / "spline.md").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      cfg.quick = true;
    } else if (a == "--out" && i + 1 < argc) {
      cfg.out = argv[++i];
    } else if (a == "--child-wendland" && i + 1 < argc) {
      return child_wendland(std::stol(argv[++i]));
    } else {
      std::cerr << "usage: workspan_bench_spline [--quick] [--out DIR]\n";
      return 2;
    }
  }
  try {
    return run(cfg);
  } catch (const std::exception& e) {
    std::cerr << "workspan_bench_spline: error: " << e.what() << "\n";
    return 1;
  }
}

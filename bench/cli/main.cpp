// SPDX-License-Identifier: GPL-3.0-or-later
// workspan_bench_cli: what the command line adds to the library (issue 11). `workspan tps
// fit` on n landmark pairs, the whole process, against the library's fit_spline in this
// process; `workspan apply` on m points, the whole process, against read_points + evaluate +
// write_csv in this process; `workspan map` from two simulated 45 s demonstrations at 1 kHz,
// the whole process, against build_map in this process, stage by stage. Median of the
// repeats; writes cli.csv and cli.md.
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/first_touch.h"
#include "bench_support/interrupt.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/report.h"
#include "bench_support/scipy_peer.h"
#include "bench_support/tables.h"
#include "bench_support/timing.h"
#include "common/csv.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "io/points.h"
#include "mapping/mapping_file.h"
#include "pipeline/pipeline.h"

namespace {

namespace fs = std::filesystem;
using workspan::bench::median;
using workspan::bench::seconds_of;

// The workspan executable with `args`, stdout to /dev/null; wall seconds. Exits on failure.
std::string workspan_executable = WORKSPAN_EXECUTABLE;

// A pause before each spawned run, a precaution: OpenBLAS's idle threads keep polling for a
// while after a call, and this process's would share the two cores with the child.
constexpr auto kSettle = std::chrono::milliseconds(250);

// scipy's in-process evaluation of work/points-scipy.f64 through the pairs map-source.f64 ->
// map-target.f64 (thin_plate_spline, degree 1: the paper kernel's interpolant): the median of
// `repeats` calls, or a note when scipy could not run.
struct ScipyEval {
  bool ok = false;
  double seconds = 0.0;
  std::string note;
};
ScipyEval scipy_eval(const fs::path& work, int repeats) {
  ScipyEval e;
  workspan::bench::ScipyPeer scipy;
  scipy.dir = work;
  scipy.available = workspan::bench::python_can_import("scipy");
  nlohmann::json task;
  task["kind"] = "eval";
  task["kernel"] = "thin_plate_spline";
  task["repeats"] = repeats;
  task["source"] = (work / "map-source.f64").string();
  task["target"] = (work / "map-target.f64").string();
  task["query"] = (work / "points-scipy.f64").string();
  const std::string id = scipy.add(task);
  scipy.run(600.0);
  if (const auto res = scipy.result(id); res && res->contains("eval_s")) {
    e.seconds = (*res)["eval_s"].get<double>();
    e.ok = true;
  } else {
    e.note = scipy.note.empty() ? "scipy is not installed" : scipy.note;
  }
  return e;
}

double run_program(const std::string& program, const std::vector<std::string>& args) {
  std::this_thread::sleep_for(kSettle);
  std::vector<std::string> argv{program};
  argv.insert(argv.end(), args.begin(), args.end());
  workspan::bench::PeerOptions o;
  o.discard_stdout = true;
  o.timeout = 600.0;
  workspan::bench::PeerResult r;
  const double s = seconds_of([&] { r = workspan::bench::run_peer(argv, o); });
  if (!r.ok()) {
    std::cerr << "workspan_bench_cli: " << r.error << "\n";
    std::exit(1);
  }
  return s;
}

double run_workspan(const std::vector<std::string>& args) {
  return run_program(workspan_executable, args);
}

// n landmark pairs: points on an ellipsoid and a smooth nonlinear warp of them.
void landmarks(Eigen::Index n, Eigen::MatrixX3d& S, Eigen::MatrixX3d& T) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  S.resize(n, 3);
  T.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector3d u(normal(rng), normal(rng), normal(rng));
    u.normalize();
    const Eigen::Vector3d s = u.cwiseProduct(Eigen::Vector3d(0.19, 0.13, 0.095));
    S.row(i) = s;
    T.row(i) = 1.3 * s + 0.02 * (7.0 * s).array().sin().matrix() + Eigen::Vector3d(0.4, 0, 0.1);
  }
}

int run(int argc, char** argv) {
  // A fresh process of the library (this executable) reading, fitting and writing what `workspan
  // tps fit` does: what the command line adds is the difference.
  if (argc == 5 && std::string(argv[1]) == "--fit-once") {
    using namespace workspan;
    const Eigen::MatrixX3d S = read_points(argv[2]), T = read_points(argv[3]);
    write_mapping(argv[4], fit_spline(S, T, FitOptions{}));
    return 0;
  }
  bool quick = false;
  int repeats = 0;
  fs::path out = "results/bench";
  if (!workspan::bench::Args("workspan_bench_cli")
           .flag("--quick", quick)
           .option("--out", "DIR", out)
           .option("--repeats", "N",
                   [&](const std::string& v) { repeats = std::max(1, std::atoi(v.c_str())); })
           // another build of the command line, e.g. an older one
           .option("--workspan", "PATH", workspan_executable)
           .parse(argc, argv))
    return 2;
  const Eigen::Index n_fit = quick ? 200 : 2000;
  const Eigen::Index n_map = quick ? 100 : 1000;
  const Eigen::Index m = quick ? 10000 : 1000000;
  const Eigen::Index m_scipy = quick ? 2000 : 200000;  // apply against scipy (issue 11: >= 8x)
  if (repeats == 0) repeats = quick ? 1 : 5;
  const std::string load_before = workspan::bench::load_average();
  workspan::bench::make_out_folder(out);  // removed again when a signal stops the run
  // The inputs and outputs of the timed commands, in a scratch folder: in --out (cli-inputs/), a
  // signal that ended the run left them there beside the tables.
  const fs::path work =
      fs::temp_directory_path() / ("workspan-bench-cli-" + std::to_string(::getpid()));
  fs::create_directories(work);
  const workspan::bench::RemovedWhenDone work_removed{work};  // also when a write fails
  // The tables are written whole or not at all, each write checked.
  workspan::OutputTransaction tx;
  const fs::path csv_path = tx.stage(out / "cli.csv");
  const fs::path md_path = tx.stage(out / "cli.md");
  using namespace workspan;

  Eigen::MatrixX3d S, T;
  landmarks(n_fit, S, T);
  write_csv_points(work / "source.csv", S);
  write_csv_points(work / "target.csv", T);
  Eigen::MatrixX3d S2, T2;
  landmarks(n_map, S2, T2);
  write_mapping(work / "map.json", fit_spline(S2, T2, FitOptions{}));
  {
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> box(-0.2, 0.2);
    Eigen::MatrixX3d P(m, 3);
    for (Eigen::Index i = 0; i < m; ++i)
      for (int k = 0; k < 3; ++k) P(i, k) = box(rng);
    write_csv_points(work / "points.csv", P);
    // The first m_scipy of them for the row against scipy (CSV for apply, float64 for scipy),
    // with the landmark pairs of map.json.
    write_csv_points(work / "points-scipy.csv", P.topRows(m_scipy));
    bench::write_f64(work / "points-scipy.f64", P.topRows(m_scipy));
    bench::write_f64(work / "map-source.f64", S2);
    bench::write_f64(work / "map-target.f64", T2);
  }

  // The inputs on disk before anything is timed: `workspan tps fit` syncs its output, and on
  // ext4 (ordered data) that sync would otherwise also write the 10^6-point file out.
  ::sync();

  // tps fit: the library's fit alone, the in-process read + fit + write, the whole process.
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<double> fit, fit_io, fit_cli, fit_fresh;
  for (int r = 0; r < repeats; ++r) {
    Eigen::MatrixX3d A, B;
    fit_io.push_back(seconds_of([&] {
      A = read_points(work / "source.csv");
      B = read_points(work / "target.csv");
      ThinPlateSpline g = fit_spline(A, B, FitOptions{});
      write_mapping(work / "fit-inproc.json", g);
    }));
    fit.push_back(seconds_of([&] { (void)fit_spline(A, B, FitOptions{}); }));
    fit_cli.push_back(
        run_workspan({"tps", "fit", "--source", (work / "source.csv").string(), "--target",
                      (work / "target.csv").string(), "-o", (work / "fit-cli.json").string()}));
    fit_fresh.push_back(
        run_program(self, {"--fit-once", (work / "source.csv").string(),
                           (work / "target.csv").string(), (work / "fit-fresh.json").string()}));
  }
  // apply: read, evaluate, write in this process, and the whole process.
  std::vector<double> rd, ev, wr, ap_cli;
  const Mapping g = read_map(work / "map.json");
  for (int r = 0; r < repeats; ++r) {
    Eigen::MatrixX3d P, Y;
    rd.push_back(seconds_of([&] { P = read_points(work / "points.csv"); }));
    ev.push_back(seconds_of([&] { Y = g.evaluate(P); }));
    wr.push_back(seconds_of([&] { write_csv_points(work / "apply-inproc.csv", Y); }));
    ap_cli.push_back(
        run_workspan({"apply", (work / "map.json").string(), "--in", (work / "points.csv").string(),
                      "-o", (work / "apply-cli.csv").string()}));
  }
  // apply of m_scipy points, whole process, against scipy's RBFInterpolator evaluating the same
  // points through the same landmark pairs in its own process (bench/peers/scipy_rbf.py: the
  // median of `repeats` calls, the fit not counted).
  std::vector<double> ap_scipy_cli;
  for (int r = 0; r < repeats; ++r) {
    ap_scipy_cli.push_back(run_workspan({"apply", (work / "map.json").string(), "--in",
                                         (work / "points-scipy.csv").string(), "-o",
                                         (work / "apply-scipy-cli.csv").string()}));
  }
  const ScipyEval scipy = scipy_eval(work, repeats);
  // map: wrist -> pot (simulate seeds 1 and 2), the recommended preset. In process, each
  // stage's wall time from the report; the check split into g(master boundary) (its
  // refinement through g) and the measures (folds, distances, reach, timing).
  const double map_duration = quick ? 5.0 : 45.0;
  demo::SimulationOptions so;
  so.duration = map_duration;
  so.scenario = "wrist";
  so.seed = 1;
  const Eigen::MatrixX3d master = demo::simulate(so).positions;
  so.scenario = "pot";
  so.seed = 2;
  const Eigen::MatrixX3d slave = demo::simulate(so).positions;
  write_csv_points(work / "master.csv", master);
  write_csv_points(work / "slave.csv", slave);
  const char* stage_names[] = {"master: filter",
                               "master: boundary",
                               "slave: filter",
                               "slave: boundary",
                               "landmarks",
                               "fit",
                               "rounding (the smoothness goal's passes and refits)",
                               "g(master boundary)",
                               "check measures",
                               "whole build_map"};
  constexpr int kStages = 10;
  std::vector<std::vector<double>> stage(kStages);
  std::vector<double> map_cli;
  const MapOptions map_opts = map_options(MapPreset::Recommended);
  for (int r = 0; r < repeats; ++r) {
    const MapResult res = build_map(master, slave, map_opts);
    const MapReport& mr = res.report;
    const double parts[kStages] = {mr.master.filter_seconds, res.master_boundary.seconds,
                                   mr.slave.filter_seconds,  res.slave_boundary.seconds,
                                   mr.landmark_seconds,      mr.fit_seconds,
                                   mr.rounding_seconds,      mr.check_seconds - mr.quality.seconds,
                                   mr.quality.seconds,       mr.total_seconds};
    for (int k = 0; k < kStages; ++k) stage[std::size_t(k)].push_back(parts[k]);
    map_cli.push_back(
        run_workspan({"map", "--master", (work / "master.csv").string(), "--slave",
                      (work / "slave.csv").string(), "-o", (work / "map-cli.json").string()}));
  }
  const double f = median(fit), fio = median(fit_io), fc = median(fit_cli), ff = median(fit_fresh);
  const double r0 = median(rd), e0 = median(ev), w0 = median(wr), ac = median(ap_cli);
  const double base = r0 + e0 + w0;
  const double start = median([&] {
    std::vector<double> v;
    for (int r = 0; r < repeats; ++r) v.push_back(run_workspan({"--version"}));
    return v;
  }());

  // What a fresh process pays for memory that a repeat in one process already has: the fit's
  // kernel matrix alone is n_fit^2 doubles (first_touch.h).
  const std::size_t kernel_bytes = std::size_t(n_fit) * std::size_t(n_fit) * sizeof(double);
  const bench::FirstTouch touch = bench::probe_first_touch(kernel_bytes, repeats);

  std::ostringstream csv;
  csv << "command,n,m,in_process_s,cli_s,ratio,target\n";
  csv << "tps fit," << n_fit << ",," << f << "," << fc << "," << fc / f << ",1.5\n";
  csv << "tps fit against a fresh process," << n_fit << ",," << ff << "," << fc << "," << fc / ff
      << ",\n";
  csv << "apply," << n_map << "," << m << "," << base << "," << ac << "," << ac / base << ",1.5\n";
  const double as = median(ap_scipy_cli);
  csv << "apply against scipy's in-process evaluation," << n_map << "," << m_scipy << ",";
  if (scipy.ok) csv << scipy.seconds;
  csv << "," << as << ",";
  if (scipy.ok) csv << scipy.seconds / as;
  csv << ",8 (scipy / cli)\n";
  const double map_total = median(stage[kStages - 1]), map_whole = median(map_cli);
  csv << "map," << master.rows() << "," << slave.rows() << "," << map_total << "," << map_whole
      << "," << map_whole / map_total << ",0.05 s whole process\n";
  std::ostringstream md;
  using bench::fixed;
  md << "# Command line benchmark\n\n";
  bench::Header header =
      bench::run_header(bench::command_line("workspan_bench_cli", argc, argv), load_before);
  header.emplace_back("command line timed", workspan_executable);
  bench::write_header(md, header);
  md << "\nMedian of " << repeats
     << " runs; times in ms; `workspan --version` (start-up alone): " << fixed(1e3 * start, 1)
     << " ms.\n\n"
     << "| command | landmarks | points | in process | parts | whole process | ratio | target "
        "|\n|---|--:|--:|--:|---|--:|--:|---|\n"
     << "| tps fit | " << n_fit << " |  | " << fixed(1e3 * f, 1) << " | fit_spline "
     << fixed(1e3 * f, 1) << "; read + fit + write " << fixed(1e3 * fio, 1)
     << "; the same in a fresh process " << fixed(1e3 * ff, 1) << " (" << fixed(fc / ff, 2)
     << "x of it) | " << fixed(1e3 * fc, 1) << " | " << fixed(fc / f, 2)
     << " | <= 1.5: " << (fc / f <= 1.5 ? "met" : "missed") << " |\n"
     << "| apply | " << n_map << " | " << m << " | " << fixed(1e3 * base, 1) << " | read "
     << fixed(1e3 * r0, 1) << ", evaluate " << fixed(1e3 * e0, 1) << ", write "
     << fixed(1e3 * w0, 1) << " | " << fixed(1e3 * ac, 1) << " | " << fixed(ac / base, 2)
     << " | <= 1.5: " << (ac / base <= 1.5 ? "met" : "missed") << " |\n"
     << "| apply, against scipy | " << n_map << " | " << m_scipy << " |  | "
     << (scipy.ok ? "scipy's RBFInterpolator evaluation in its own process " +
                        fixed(1e3 * scipy.seconds, 1) + " (the ratio is scipy / whole process)"
                  : scipy.note)
     << " | " << fixed(1e3 * as, 1) << " | " << (scipy.ok ? fixed(scipy.seconds / as, 2) : "")
     << " | >= 8: "
     << (!scipy.ok                   ? "not measured"
         : scipy.seconds / as >= 8.0 ? "met"
                                     : "missed")
     << " |\n";
  const auto rate = [&](double seconds) {
    return seconds > 0.0 ? fixed(1e3 * seconds, 1) + " ms (" +
                               fixed(double(kernel_bytes) / seconds / 1e9, 2) + " GB/s)"
                         : std::string("not measured (the mapping failed)");
  };
  md << "\nFresh memory (bench_support/first_touch.h, median of " << repeats
     << "): a new mapping of " << fixed(double(kernel_bytes) / 1e6, 0)
     << " MB, the size of the tps fit's kernel matrix, first written in "
     << rate(touch.small_pages_s) << " with 4 KiB pages and " << rate(touch.huge_pages_s)
     << " with huge pages advised" << (touch.huge_advised ? "" : " (the advice was refused)")
     << ". A fresh process pays this for every buffer it fills; the in-process repeats do not.\n";
  md << "\n`workspan map --master wrist.csv --slave pot.csv` (recommended preset; simulate seeds 1 "
        "and 2, "
     << fixed(map_duration, 0) << " s at 1 kHz: " << master.rows() << " and " << slave.rows()
     << " samples): build_map in this process, stage by stage (median of each), and the whole "
        "process: "
     << fixed(1e3 * map_whole, 1)
     << " ms, target <= 50 ms: " << (map_whole <= 0.05 ? "met" : "missed") << ".\n\n"
     << "| stage | ms | share of build_map |\n|---|--:|--:|\n";
  double listed = 0.0;
  for (int k = 0; k < kStages; ++k) {
    const double t = median(stage[std::size_t(k)]);
    if (k == kStages - 1) {  // what no stage above times: mostly the boundaries' measures
      md << "| the rest (each boundary's samples-inside measure, option checks) | "
         << fixed(1e3 * (t - listed), 1) << " | " << fixed(100.0 * (t - listed) / map_total, 1)
         << " % |\n";
    } else {
      listed += t;
    }
    md << "| " << stage_names[k] << " | " << fixed(1e3 * t, 1) << " | "
       << fixed(100.0 * t / map_total, 1) << " % |\n";
  }
  md << "| whole process (`workspan map`) | " << fixed(1e3 * map_whole, 1) << " | |\n";
  write_text_file(csv_path, csv.str());
  write_text_file(md_path, md.str());
  tx.commit();
  std::cout << md.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // was std::terminate: an abort, cli-inputs/ left behind
    std::cerr << "workspan_bench_cli: error: " << e.what() << "\n";
    return 1;
  }
}

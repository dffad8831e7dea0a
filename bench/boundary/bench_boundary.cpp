// SPDX-License-Identifier: GPL-3.0-or-later
// workspan_bench_boundary [--quick] [--out DIR] [--no-peers]
//
// Times every boundary method (slices, convex by Qhull and by CGAL convex_hull_3, alpha
// shape, alpha wrap with its defaults) on a convex (sphere) and a C-shaped cloud of uniform
// samples, 10^4 .. 10^6 of them, and Open3D's convex hull and alpha shape on the same clouds
// in the same run (bench/peers/open3d_boundary.py through /usr/bin/python3). Writes
// boundary.csv and boundary.md (its header: command, date, machine, load, compiler, build
// type) into DIR.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/interrupt.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/report.h"
#include "bench_support/timing.h"
#include "boundary/boundary.h"
#include "common/output.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"

namespace {

using namespace workspan;

struct Result {
  std::string cloud;
  int samples = 0;
  std::string method;
  double seconds = 0.0;  ///< median; NaN when not run
  double volume = std::nan("");
  long faces = 0;
  std::string note;
};

using bench::fixed;

int run(int argc, char** argv) {
  bool quick = false, peers = true;
  std::filesystem::path out_dir = "results/bench";
  if (!bench::Args("workspan_bench_boundary")
           .flag("--quick", quick)
           .option("--out", "DIR", out_dir)
           .flag("--no-peers", [&] { peers = false; })
           .parse(argc, argv))
    return 2;
  workspan::bench::make_out_folder(out_dir);  // removed again when a signal stops the run
  // The tables are written whole or not at all, each write checked: a full disk left boundary.md
  // cut short, and the run exit 0.
  workspan::OutputTransaction tx;
  const std::filesystem::path csv_path = tx.stage(out_dir / "boundary.csv");
  const std::filesystem::path md_path = tx.stage(out_dir / "boundary.md");
  const std::string load_before = bench::load_average();
  const std::vector<int> sizes =
      quick ? std::vector<int>{2000} : std::vector<int>{10000, 45000, 100000, 1000000};
  // Sizes above these caps take minutes (and gigabytes): the table says "not run".
  const int alpha_shape_cap = quick ? 2000 : 45000;
  const int open3d_alpha_cap = quick ? 2000 : 45000;
  const std::string peer_script =
      std::string(WORKSPAN_SOURCE_DIR) + "/bench/peers/open3d_boundary.py";
  const bool have_peer = peers && bench::python_can_import("open3d");

  std::vector<Result> results;
  for (const TestShape shape : {TestShape::Sphere, TestShape::CShape}) {
    const std::string cloud = shape == TestShape::Sphere ? "convex (sphere)" : "C-shape";
    for (const int n : sizes) {
      const Eigen::MatrixX3d P = sample_shape(shape, n, 42);
      // Fast methods: median of 5 runs below 10^6 samples; the slow ones run once.
      const int fast_repeat = quick ? 1 : (n <= 100000 ? 5 : 1);
      double shape_alpha = 0.0;
      const auto measure = [&](const std::string& label, BoundaryOptions o, int cap) {
        const bool slow =
            o.method == BoundaryMethod::AlphaShape || o.method == BoundaryMethod::AlphaWrap;
        const int repeat = slow ? 1 : fast_repeat;
        Result r{cloud, n, label, std::nan(""), std::nan(""), 0, ""};
        if (n > cap) {
          r.note = "not run above " + std::to_string(cap) + " samples (too slow)";
          results.push_back(r);
          return;
        }
        Boundary b;
        r.seconds = bench::time_median([&] { b = compute_boundary(P, o); }, repeat);
        r.volume = volume(b.mesh);
        r.faces = static_cast<long>(b.mesh.F.rows());
        if (o.method == BoundaryMethod::Slices) r.note = std::to_string(b.bands) + " bands";
        if (o.method == BoundaryMethod::AlphaShape) {
          shape_alpha = b.alpha;
          r.note = "alpha " + fixed(b.alpha * 1e6, 2) + " mm^2";
        }
        if (o.method == BoundaryMethod::AlphaWrap) {
          r.note = "alpha " + fixed(b.alpha * 1e3, 1) + " mm, offset " + fixed(b.offset * 1e3, 2) +
                   " mm";
        }
        results.push_back(r);
        std::cerr << cloud << " " << n << " " << label << ": " << fixed(r.seconds * 1e3, 1)
                  << " ms\n";
      };
      BoundaryOptions o;
      o.method = BoundaryMethod::Slices;
      measure("slices", o, 1 << 30);
      o.method = BoundaryMethod::Convex;
      o.hull = HullEngine::Qhull;
      measure("convex (Qhull, default)", o, 1 << 30);
      o.hull = HullEngine::Cgal;
      measure("convex (CGAL convex_hull_3)", o, 1 << 30);
      o.method = BoundaryMethod::AlphaShape;
      measure("alpha-shape", o, alpha_shape_cap);
      o.method = BoundaryMethod::AlphaWrap;
      measure("alpha-wrap", o, 1 << 30);

      if (!have_peer) continue;
      const std::filesystem::path xyz = out_dir / ("boundary_cloud_" + std::to_string(n) + ".xyz");
      {
        std::ofstream f(xyz);
        for (Eigen::Index i = 0; i < P.rows(); ++i)
          f << format_g(P(i, 0), 17) << " " << format_g(P(i, 1), 17) << " " << format_g(P(i, 2), 17)
            << "\n";
      }
      // Open3D's alpha is a radius; CGAL's a squared radius: give it the same sphere.
      const double o3d_alpha =
          n <= open3d_alpha_cap && shape_alpha > 0.0 ? std::sqrt(shape_alpha) : 0.0;
      // (Open3D's alpha shape takes seconds: its median of 3 is still short of a minute.)
      bench::PeerOptions po;
      po.timeout = 1800.0;
      const bench::PeerResult peer = bench::run_peer(
          {bench::kPython, peer_script, "--in", xyz.string(), "--hull", "--alpha",
           fixed(o3d_alpha, 9), "--repeat", std::to_string(n <= 100000 && !quick ? 3 : 1)},
          po);
      std::filesystem::remove(xyz);
      Result hull{cloud, n, "Open3D compute_convex_hull", std::nan(""), std::nan(""), 0, ""};
      Result alpha{cloud, n, "Open3D alpha shape", std::nan(""), std::nan(""), 0, ""};
      try {
        if (!peer.ok()) throw std::runtime_error(peer.error);
        const auto j = nlohmann::json::parse(peer.out);
        hull.seconds = j["hull"]["seconds"];
        hull.faces = j["hull"]["faces"];
        if (!j["hull"]["volume_m3"].is_null()) hull.volume = j["hull"]["volume_m3"];
        hull.note = "open3d " + j["open3d"].get<std::string>();
        if (j.contains("alpha_shape")) {
          const auto& a = j["alpha_shape"];
          alpha.seconds = a["seconds"];
          alpha.faces = a["faces"];
          if (!a["volume_m3"].is_null()) alpha.volume = a["volume_m3"];
          alpha.note = std::string("radius ") + fixed(a["alpha_m"].get<double>() * 1e3, 2) + " mm" +
                       (a["watertight"].get<bool>() ? "" : ", not watertight (no volume)");
        } else {
          alpha.note = "not run above " + std::to_string(open3d_alpha_cap) + " samples (too slow)";
        }
      } catch (const std::exception& e) {
        hull.note = alpha.note = std::string("peer failed: ") + e.what();
      }
      results.push_back(hull);
      results.push_back(alpha);
    }
  }

  // Ratios to the peer measured in the same run, and the targets of issue 4.
  std::map<std::string, double> t;
  for (const Result& r : results)
    t[r.cloud + "|" + std::to_string(r.samples) + "|" + r.method] = r.seconds;
  const auto time_of = [&](const Result& r, const std::string& method) {
    const auto it = t.find(r.cloud + "|" + std::to_string(r.samples) + "|" + method);
    return it == t.end() ? std::nan("") : it->second;
  };
  const auto ratio = [&](const Result& r) {
    if (r.method == "Open3D compute_convex_hull")
      return r.seconds / time_of(r, "convex (Qhull, default)");
    if (r.method == "Open3D alpha shape") return r.seconds / time_of(r, "alpha-shape");
    return std::nan("");
  };
  const auto target = [&](const Result& r) -> std::string {
    if (std::isnan(r.seconds)) return "";
    if (r.samples == 45000) {
      if (r.method == "slices" || r.method == "convex (Qhull, default)") {
        return std::string("< 30 ms: ") + (r.seconds < 0.030 ? "met" : "missed");
      }
      if (r.method == "alpha-wrap")
        return std::string("< 1 s: ") + (r.seconds < 1.0 ? "met" : "missed");
    }
    if (r.samples == 1000000 && r.method == "convex (Qhull, default)") {
      return "<= Qhull: met (the default is Qhull)";
    }
    if (r.samples == 1000000 && r.method == "convex (CGAL convex_hull_3)") {
      return std::string("<= Qhull: ") +
             (r.seconds <= time_of(r, "convex (Qhull, default)") ? "met" : "missed");
    }
    return "";
  };

  std::ostringstream csv;
  csv << "cloud,samples,method,seconds,volume_m3,faces,ratio_peer_over_workspan,target,note\n";
  for (const Result& r : results) {
    csv << '"' << r.cloud << "\"," << r.samples << ",\"" << r.method << "\"," << fixed(r.seconds, 6)
        << "," << (std::isnan(r.volume) ? "" : fixed(r.volume, 9)) << "," << r.faces << ","
        << (std::isnan(ratio(r)) ? "" : fixed(ratio(r), 3)) << ",\"" << target(r) << "\",\""
        << r.note << "\"\n";
  }
  std::ostringstream md;
  md << "# Boundary benchmark\n\n";
  bench::write_header(
      md,
      bench::run_header(bench::command_line("workspan_bench_boundary", argc, argv), load_before));
  md << "\nUniform samples of a sphere (radius 0.1 m) and of the C-shape (tests/support/shapes.h); "
        "slices and convex: median of "
     << (quick ? "1 run" : "5 runs (1 at 10^6)")
     << "; alpha shape and alpha wrap: one run; Open3D: median of 3 (1 at 10^6). "
     << "Time is the whole compute_boundary call (input checks, method, mesh check). "
     << "Ratio = Open3D time / workspan time for the same method on the same cloud"
     << (have_peer ? "" : " (Open3D not available in this run)") << ".\n\n"
     << "| cloud | samples | method | time (ms) | volume (cm^3) | faces | Open3D / workspan | "
        "target | note |\n|---|---:|---|---:|---:|---:|---:|---|---|\n";
  for (const Result& r : results) {
    md << "| " << r.cloud << " | " << r.samples << " | " << r.method << " | "
       << fixed(r.seconds * 1e3, 1) << " | " << fixed(r.volume * 1e6, 1) << " | "
       << (std::isnan(r.seconds) ? "-" : std::to_string(r.faces)) << " | "
       << (std::isnan(ratio(r)) ? "" : fixed(ratio(r), 2)) << " | " << target(r) << " | " << r.note
       << " |\n";
  }
  workspan::write_text_file(csv_path, csv.str());
  workspan::write_text_file(md_path, md.str());
  tx.commit();
  std::cout << "wrote " << (out_dir / "boundary.csv").string() << " and "
            << (out_dir / "boundary.md").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a table that cannot be written: no abort, no table
    std::cerr << "workspan_bench_boundary: error: " << e.what() << "\n";
    return 1;
  }
}

// SPDX-License-Identifier: GPL-3.0-or-later
// workspan landmarks: landmark pairs on a master and a slave boundary (paper section III-B).
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "cli/command.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "io/mesh_io.h"
#include "landmarks/landmarks.h"
#include "pipeline/reports.h"

namespace workspan::cli {
namespace {

struct LandmarksCliOptions {
  std::string master;
  std::string slave;
  std::string method;
  int d = 10;
  int count = 100;
  double c_theta = PaperRayOptions{}.c_theta;
  double c_phi = PaperRayOptions{}.c_phi;
  std::string centre = "median";
  std::string out;
  std::string rays;
  std::string report;
  CLI::Option* d_flag = nullptr;  // paper-rays only
  CLI::Option* c_theta_flag = nullptr;
  CLI::Option* c_phi_flag = nullptr;
  CLI::Option* count_flag = nullptr;  // fibonacci and angle-matched
};

void run_landmarks(const LandmarksCliOptions& o) {
  LandmarkOptions options;
  options.method = parse_landmark_method(o.method);
  options.centre = parse_centre_method(o.centre);
  options.paper.d = o.d;
  options.paper.c_theta = o.c_theta;
  options.paper.c_phi = o.c_phi;
  options.count = o.count;
  // A flag of the other methods was ignored (`--method fibonacci --d 5` cast 100 rays).
  const std::string chosen = "--method " + o.method;
  if (options.method == LandmarkMethod::PaperRays) {
    refuse_unused_flag(o.count_flag, "--count", "--method fibonacci or angle-matched", chosen);
  } else {
    refuse_unused_flag(o.d_flag, "--d", "--method paper-rays", chosen);
    refuse_unused_flag(o.c_theta_flag, "--c-theta", "--method paper-rays", chosen);
    refuse_unused_flag(o.c_phi_flag, "--c-phi", "--method paper-rays", chosen);
  }
  // Check the numbers before any file work, so that a bad flag costs nothing.
  if (options.method == LandmarkMethod::PaperRays) {
    (void)paper_ray_directions(options.paper);
  } else {
    (void)fibonacci_directions(options.count);
  }

  OutputTransaction tx;  // stage first: a bad output path fails before any work
  const auto pairs_path = tx.stage(o.out);
  const auto rays_path = o.rays.empty() ? std::filesystem::path() : tx.stage(o.rays);
  const auto tubes = o.rays.empty() ? std::filesystem::path() : tx.stage(tubes_path(o.rays));
  const auto report_path = o.report.empty() ? std::filesystem::path() : tx.stage(o.report);

  const TriangleMesh master = read_mesh(o.master);
  const TriangleMesh slave = read_mesh(o.slave);
  // Named by their files: the library's messages say which boundary is at fault (an open
  // mesh, no interior point for the rays) by these names. Without a MeshQuery: none is made
  // here otherwise, and one made for them (closed = false) cost more than the hierarchies it
  // saves (a UV sphere of 1,000,000 triangles as --slave: 4.3 -> 4.85 s and 638 -> 798 MB with
  // --centre deepest, 2.8 -> 3.4 s with median; the landmarks the same to the bit).
  const LandmarkBoundary master_rays(master, options.centre, "master boundary '" + o.master + "'");
  const LandmarkBoundary slave_rays(slave, options.centre, "slave boundary '" + o.slave + "'");
  const LandmarkPairs pairs = compute_landmarks(master_rays, slave_rays, options);

  Eigen::MatrixXd table(pairs.master.rows(), 6);
  table << pairs.master, pairs.slave;
  write_csv(pairs_path, {"mx", "my", "mz", "sx", "sy", "sz"}, table);
  if (!rays_path.empty()) {
    Eigen::MatrixX3d V;
    Eigen::MatrixX2i E;
    landmark_ray_lines(pairs, V, E);
    write_line_set(rays_path, tubes, V, E);
  }
  if (!report_path.empty()) {
    write_text_file(report_path, nlohmann::json::parse(landmark_report_json(pairs)).dump(2) + "\n");
  }
  tx.commit();

  const LandmarkReport& r = pairs.report;
  std::cout << "landmarks: " << landmark_method_name(r.method) << ", " << pairs.master.rows()
            << " pairs from " << r.rays << " directions; merged " << r.merged << ", misses "
            << r.master.misses.size() << " (master) " << r.slave.misses.size()
            << " (slave), smallest ray separation "
            << r.ray_set.min_separation * 180.0 / std::numbers::pi << " deg, repeats "
            << r.ray_set.repeats << "\n";
  std::cout << "landmarks: rays start " << r.master.inscribed_radius << " m (master, "
            << origin_method_name(r.master.origin_method) << ") and " << r.slave.inscribed_radius
            << " m (slave, " << origin_method_name(r.slave.origin_method)
            << ") inside their boundaries\n";
  if (r.master.origin_moved || r.slave.origin_moved) {
    std::cout << "landmarks: the " << (r.master.origin_moved ? "master" : "")
              << (r.master.origin_moved && r.slave.origin_moved ? " and " : "")
              << (r.slave.origin_moved ? "slave" : "")
              << " centre lies outside its boundary or on it; rays start at an interior point\n";
  }
  if (!r.energies.empty()) {
    std::cout << "landmarks: bending energy per sweep:";
    for (double e : r.energies) std::cout << " " << e;
    std::cout << " (dropped " << r.dropped << ", re-paired " << r.repaired << ")\n";
  }
}

void add_landmarks(CLI::App& app) {
  auto opts = std::make_shared<LandmarksCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("landmarks",
                         "landmark pairs on a master and a slave boundary (paper rays, Fibonacci "
                         "rays or angle-matched vertices)");
  cmd->add_option("--master", opts->master, "master boundary mesh (closed: .ply .off .obj .stl)")
      ->required();
  cmd->add_option("--slave", opts->slave, "slave boundary mesh (closed)")->required();
  cmd->add_option("--method", opts->method, "paper-rays | fibonacci | angle-matched")->required();
  opts->d_flag =
      cmd->add_option(
             "--d", opts->d,
             "paper-rays: d*d rays of eq. 10-11 (2 <= d <= 141; the rays repeat directions, "
             "and the spline needs 5 distinct pairs: d = 2 never gives them)")
          ->capture_default_str();
  opts->count_flag =
      cmd->add_option("--count", opts->count,
                      "fibonacci: rays; angle-matched: seed directions (5 <= N <= 20000; a seed "
                      "pairs only where both boundaries have a vertex within 15 degrees of it, on "
                      "convex boundaries about 1 in 10, seeds that pick the same vertex give one "
                      "pair, and each N seeds other directions: a few seeds give few pairs, not "
                      "always more for a larger N)")
          ->capture_default_str();
  opts->c_theta_flag =
      cmd->add_option("--c-theta", opts->c_theta,
                      "paper-rays: constant c of eq. 11 for theta (rad, between -2 pi and 2 pi)")
          ->capture_default_str();
  opts->c_phi_flag =
      cmd->add_option("--c-phi", opts->c_phi,
                      "paper-rays: constant c of eq. 11 for phi (rad, between -2 pi and 2 pi)")
          ->capture_default_str();
  cmd->add_option("--centre", opts->centre,
                  "ray origin: median (per-axis, of the vertices; the paper's) | centroid (of "
                  "the volume) | deepest (centre of the largest inscribed ball)")
      ->capture_default_str();
  cmd->add_option("-o,--out", opts->out, "landmark pairs CSV (mx,my,mz,sx,sy,sz)")
      ->required()
      ->each(output_extension("-o", ".csv", "CSV"));
  cmd->add_option("--rays", opts->rays,
                  "also write the rays as a PLY line set, and beside it as tubes (NAME_tubes.ply, "
                  "a triangle mesh that MeshLab, ParaView and Blender draw)")
      ->each(output_extension("--rays", ".ply", "PLY"));
  cmd->add_option("--report", opts->report, "also write the report as JSON")
      ->each(output_extension("--report", ".json", "JSON"));
  cmd->callback([opts] { run_landmarks(*opts); });
}

const CommandRegistration landmarks_registration{420, &add_landmarks};

}  // namespace
}  // namespace workspan::cli

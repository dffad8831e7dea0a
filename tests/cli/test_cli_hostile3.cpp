// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the third hostile-input campaign (issue 14, "tried again"): each
// class it found, reproduced small. Threads the system refuses, OpenBLAS past the hardware's
// threads under a memory limit, a mapping file whose numbers are each fine but together not
// the map that was written, non-finite set points in replay, a spike whose squared distances
// overflow, a CSV with a byte order mark, text after an OFF mesh's faces, a two-corner face in a
// PLY point file, and a whole number past 64 bits.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <tuple>

#include "common/format.h"
#include "io/points.h"
#include "support/cli_checks.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::test::check_one_line;
using workspan::test::quoted;
using workspan::test::read_text;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::source_path;
using workspan::test::write_text;
namespace fs = std::filesystem;

namespace {

/// `workspan <args>` in `dir` under a shell's `ulimit -v KB` and `timeout 120`: the exit
/// status (124 when it ran out of time).
int run_limited(const fs::path& dir, long long kilobytes, const std::string& args) {
  const std::string command = "cd " + quoted(dir) + " && (ulimit -v " + std::to_string(kilobytes) +
                              " && exec timeout 120 '" WORKSPAN_EXE "' " + args +
                              ") >/dev/null 2>" + quoted(dir / "limited.err");
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// The radial map (and the flow map) of the shipped container -> mug demonstrations in `dir`.
void make_maps(const ScratchDir& dir) {
  const std::string master = quoted(source_path("datasets/container_demo.csv"));
  const std::string slave = quoted(source_path("datasets/mug_demo.csv"));
  REQUIRE(run_workspan("map --master " + master + " --slave " + slave + " -o " +
                       quoted(dir / "radial.json"))
              .exit_code == 0);
  REQUIRE(run_workspan("map --master " + master + " --slave " + slave + " --model flow -o " +
                       quoted(dir / "flow.json"))
              .exit_code == 0);
}

}  // namespace

TEST_CASE("cli hostile 3: threads the system refuses leave the work to the calling thread",
          "[cli][hardening]") {
#ifdef WORKSPAN_TESTS_ASAN
  WARN("not run under AddressSanitizer: its shadow memory exceeds the address-space limit");
  return;
#endif
  ScratchDir dir;
  make_maps(dir);
  REQUIRE(run_workspan("simulate --scenario container --seed 3 --duration 20 -o p.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("apply radial.json --in p.csv -o free.csv", dir.path()).exit_code == 0);
  // 1000 threads of 8 MB stacks do not fit in 3 GB of address space: the loop used to abort
  // (std::terminate from a vector of joinable threads); now the threads it got and this one
  // share the work, with the same chunks, so the same bytes.
  CHECK(run_limited(dir.path(), 3000000,
                    "--threads 1000 apply radial.json --in p.csv -o limited.csv") == 0);
  CHECK(read_text(dir / "limited.err").empty());
  CHECK(read_text(dir / "limited.csv") == read_text(dir / "free.csv"));
}

TEST_CASE("cli hostile 3: OpenBLAS gets at most the hardware's threads (a memory limit hung it)",
          "[cli][hardening]") {
#ifdef WORKSPAN_TESTS_ASAN
  WARN("not run under AddressSanitizer: its shadow memory exceeds the address-space limit");
  return;
#endif
  if (std::thread::hardware_concurrency() >= 64) {
    WARN("not run: the machine has 64 or more threads, which OpenBLAS would get");
    return;
  }
  ScratchDir dir;
  // 200 pairs on a sphere and a smooth warp of them: a dense fit, through OpenBLAS.
  std::string source = "x,y,z\n", target = "x,y,z\n";
  const Eigen::MatrixX3d P = workspan::test::random_rows(200, 7, 0.1);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose(), q = 1.2 * p + 0.01 * p.cwiseAbs2();
    source +=
        std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z()) + "\n";
    target +=
        std::to_string(q.x()) + "," + std::to_string(q.y()) + "," + std::to_string(q.z()) + "\n";
  }
  write_text(dir / "s.csv", source);
  write_text(dir / "t.csv", target);
  // With 64 threads OpenBLAS asked for a buffer per thread, failed under the limit and waited
  // for ever; capped at the hardware's threads it fits.
  CHECK(run_limited(dir.path(), 8000000,
                    "--threads 64 tps fit --source s.csv --target t.csv -o f.json") == 0);
  CHECK(fs::exists(dir / "f.json"));
}

TEST_CASE("cli hostile 3: a mapping file that no longer hits its landmarks is refused",
          "[cli][hardening]") {
  ScratchDir dir;
  make_maps(dir);
  const std::string in = quoted(source_path("datasets/container_demo.csv"));
  CHECK(run_workspan("apply radial.json --in " + in + " -o good.csv", dir.path()).exit_code == 0);
  CHECK(run_workspan("apply flow.json --in " + in + " -o good_flow.csv", dir.path()).exit_code ==
        0);
  const nlohmann::json radial = nlohmann::json::parse(read_text(dir / "radial.json"));
  const nlohmann::json flow = nlohmann::json::parse(read_text(dir / "flow.json"));
  // Each number finite and in its range, the whole not the map written: zeroed slave planes
  // sent a 10 cm pot's points metres away, one plane left open directions, a huge core scale
  // or frame scale sent everything to infinity, and repeated flow steps far beyond the target.
  std::vector<std::pair<std::string, nlohmann::json>> edits;
  nlohmann::json e = radial;
  for (auto& plane : e["hulls"]["slave_planes"]) plane = {0.0, 0.0, 0.0};
  edits.emplace_back("zeroed slave planes", e);
  e = radial;
  e["hulls"]["slave_planes"] = {{1.0, 0.0, 0.0}};
  edits.emplace_back("one slave plane", e);
  e = radial;
  e["core"]["scale"] = 1e308;
  edits.emplace_back("core scale 1e308", e);
  e = radial;
  e["slave_frame"]["scale"] = {1e300, 1.0, 1.0};
  edits.emplace_back("slave frame scale 1e300", e);
  e = flow;
  nlohmann::json steps = nlohmann::json::array();
  for (int k = 0; k < 20; ++k)
    for (const auto& step : flow["steps"]) steps.push_back(step);
  e["steps"] = steps;
  edits.emplace_back("flow steps repeated", e);
  for (const auto& [what, edited] : edits) {
    INFO(what);
    write_text(dir / "edited.json", edited.dump());
    const auto r = run_workspan("apply edited.json --in " + in + " -o q.csv", dir.path());
    check_one_line(r, 1, "does not send its landmarks onto their targets");
    CHECK_THAT(r.err, Contains("edited.json: the "));
    CHECK_FALSE(fs::exists(dir / "q.csv"));
  }
}

TEST_CASE("cli hostile 3: replay refuses set points that are not finite", "[cli][hardening]") {
  ScratchDir dir;
  make_maps(dir);
  std::string far = "x,y,z\n";
  for (int i = 0; i < 50; ++i) far += "0.01,0.01,0.01\n";
  for (int i = 0; i < 10; ++i) far += "1e308,1e308,1e308\n";
  write_text(dir / "far.csv", far);
  // apply refuses the same points ("gives non-finite values"); replay reported success.
  const auto r = run_workspan("replay radial.json --in far.csv --seconds 0.1", dir.path());
  check_one_line(r, 1, "not finite at sample 51 of 'far.csv'");
}

TEST_CASE("cli hostile 3: a spike whose squared distances overflow is an outlier, not the end",
          "[cli][hardening]") {
  ScratchDir dir;
  const Eigen::MatrixX3d P = workspan::test::random_rows(1000, 1, 0.05);
  const auto write_spike = [&](const std::string& name, const std::string& spike) {
    std::string text = "x,y,z\n";
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (i == 500) {
        text += spike + ",0.05,0.05\n";
        continue;
      }
      text += std::to_string(P(i, 0)) + "," + std::to_string(P(i, 1)) + "," +
              std::to_string(P(i, 2)) + "\n";
    }
    write_text(dir / name, text);
  };
  write_spike("spike.csv", "1e200");  // its neighbours' squared distances are inf
  write_spike("spike100.csv", "1e100");
  // The mean and deviation were inf and NaN, so every point went ("loosen the filter"); then
  // the spike went and the others were judged among themselves, unlike a spike at 1e100 whose
  // squares do not overflow. Now its distance is taken in a scaled frame: the spike goes, and
  // the rest as with the spike at 1e100.
  const auto r = run_workspan("filter --in spike.csv -o f.csv --sor 5,1", dir.path());
  REQUIRE(r.exit_code == 0);
  REQUIRE(run_workspan("filter --in spike100.csv -o f100.csv --sor 5,1", dir.path()).exit_code ==
          0);
  const std::string kept = read_text(dir / "f.csv");
  CHECK_THAT(kept, !Contains("1e+200"));
  const auto rows = std::count(kept.begin(), kept.end(), '\n') - 1;
  CHECK(rows == 999);
  CHECK(kept == read_text(dir / "f100.csv"));
}

TEST_CASE("cli hostile 3: a CSV with a byte order mark reads as without", "[cli][hardening]") {
  ScratchDir dir;
  const std::string rows = "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n";
  write_text(dir / "bom.csv", "\xEF\xBB\xBF" + rows);
  write_text(dir / "plain.csv", rows);
  REQUIRE(run_workspan("convert --in bom.csv -o bom.ply", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("convert --in plain.csv -o plain.ply", dir.path()).exit_code == 0);
  CHECK(read_text(dir / "bom.ply") == read_text(dir / "plain.ply"));
}

TEST_CASE("cli hostile 3: text after an OFF mesh's faces, and a PLY point file's 2-corner face",
          "[cli][hardening]") {
  ScratchDir dir;
  const std::string tetrahedron =
      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  write_text(dir / "end.off", tetrahedron + "# the end\n\n");
  write_text(dir / "more.off", tetrahedron + "3 0 1 2\n");
  CHECK(run_workspan("landmarks --method fibonacci --master end.off --slave end.off -o l.csv",
                     dir.path())
            .exit_code == 0);
  // A second copy, a face count too small or garbage after the faces was ignored.
  const auto more = run_workspan(
      "landmarks --method fibonacci --master more.off --slave end.off -o m.csv", dir.path());
  check_one_line(more, 1, "more.off:11:1: '3' follows the last of the 4 faces");
  CHECK_FALSE(fs::exists(dir / "m.csv"));
  // The mesh path refused a face of 2 corners; the point path read the file.
  write_text(dir / "two.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
             "property double z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
  const auto two = run_workspan("convert --in two.ply -o two.csv", dir.path());
  check_one_line(two, 1, "two.ply:13:1: face 1 lists 2 corners; a face needs at least 3");
  CHECK_FALSE(fs::exists(dir / "two.csv"));
}

TEST_CASE("cli hostile 3: a whole number past 64 bits is a usage error, not the largest",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "p.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n");
  // strtoll read 99999999999999999999 as 2^63 - 1, and --downsample kept every point.
  const auto r =
      run_workspan("filter --in p.csv -o f.csv --downsample 99999999999999999999", dir.path());
  check_one_line(r, 2, "99999999999999999999 is beyond the range of a whole number");
  CHECK_FALSE(fs::exists(dir / "f.csv"));
}

TEST_CASE("cli hostile 3: messages that pointed the wrong way, and flags without a bound",
          "[cli][hardening]") {
  ScratchDir dir;
  const std::string demo = quoted(source_path("datasets/container_demo.csv"));
  // A tetrahedron of 1e300 m and one of 1e-300 m as the object: their volumes over- and
  // underflowed, and they were "oriented inward" or "flat or collapsed".
  for (const auto& [name, scale, span] :
       {std::tuple<std::string, std::string, std::string>{"big", "1e300", "1.73e+300"},
        std::tuple<std::string, std::string, std::string>{"tiny", "1e-300", "1.73e-300"}}) {
    write_text(dir / (name + ".off"), "OFF\n4 4 0\n0 0 0\n" + scale + " 0 0\n0 " + scale +
                                          " 0\n0 0 " + scale +
                                          "\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
    const auto r = run_workspan(
        "map --master " + demo + " --slave-boundary " + name + ".off -o m.json", dir.path());
    check_one_line(r, 1, "slave boundary '" + name + ".off' spans " + span + " m");
    CHECK_THAT(r.err, Contains("give the coordinates in metres"));
    CHECK_FALSE(fs::exists(dir / "m.json"));
  }
  // A loop of links is the system's reason, not "it does not exist".
  fs::create_symlink("loop_b.csv", dir / "loop_a.csv");
  fs::create_symlink("loop_a.csv", dir / "loop_b.csv");
  check_one_line(run_workspan("convert --in loop_a.csv -o x.ply", dir.path()), 1,
                 "cannot open CSV file 'loop_a.csv': Too many levels of symbolic links");
  // A slice thickness printed as 0.000000 m; an arm's height for an object taken silently (NaN
  // too); map's --rate without an upper bound (1e308 Hz accepted).
  check_one_line(
      run_workspan("boundary --method slices --slice-thickness 1e-9 --in " + demo + " -o b.ply",
                   dir.path()),
      1, "slice thickness 1e-09 m cuts the ");
  check_one_line(
      run_workspan("simulate --scenario pot --seed 1 --body-height nan -o s.csv", dir.path()), 1,
      "--body-height = nan sets an arm's height; the object scenario 'pot' takes --dimensions");
  CHECK(run_workspan("simulate --scenario pot --seed 1 --duration 1 -o s.csv", dir.path())
            .exit_code == 0);
  check_one_line(
      run_workspan("map --master " + demo + " --slave s.csv --rate 1e308 -o m.json", dir.path()), 1,
      "--rate 1e+308 must be the master recording's sample rate in Hz, 0.01 to 1e+06");
  CHECK_FALSE(fs::exists(dir / "m.json"));
}

TEST_CASE("cli hostile 3 (recheck): splines, far points under --clamp, overflowing clouds",
          "[cli][hardening]") {
  ScratchDir dir;
  make_maps(dir);
  std::string source = "x,y,z\n", target = "x,y,z\n", big_target = "x,y,z\n";
  const Eigen::MatrixX3d P = workspan::test::random_rows(60, 3, 0.1);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose(), q = 1.1 * p + 0.02 * p.cwiseAbs2();
    const auto row = [](const Eigen::Vector3d& v) {
      return std::to_string(v.x()) + "," + std::to_string(v.y()) + "," + std::to_string(v.z()) +
             "\n";
    };
    source += row(p);
    target += row(q);
    big_target += i + 1 == P.rows() ? "1e300,1e300,1e300\n" : row(q);
  }
  write_text(dir / "s.csv", source);
  write_text(dir / "t.csv", target);
  write_text(dir / "t300.csv", big_target);
  // A target at 1e300: the spline's sums overflowed, the residual was inf and the file written.
  check_one_line(run_workspan("tps fit --source s.csv --target t300.csv -o big.json", dir.path()),
                 1, "target landmark 60 has a coordinate of 1e+300, beyond 1e+100");
  CHECK_FALSE(fs::exists(dir / "big.json"));
  // A spline file (version 1) with its weights raised by 0.01 moved points 1.6 m, exit 0.
  REQUIRE(run_workspan("tps fit --source s.csv --target t.csv -o tps.json", dir.path()).exit_code ==
          0);
  REQUIRE(run_workspan("apply tps.json --in s.csv -o q.csv", dir.path()).exit_code == 0);
  nlohmann::json spline = nlohmann::json::parse(read_text(dir / "tps.json"));
  for (auto& row : spline["weights"])
    for (auto& w : row) w = w.get<double>() + 0.01;
  write_text(dir / "edited.json", spline.dump());
  const auto edited = run_workspan("apply edited.json --in s.csv -o e.csv", dir.path());
  check_one_line(edited, 1, "the tps map does not send its landmarks onto their targets");
  CHECK_FALSE(fs::exists(dir / "e.csv"));
  // A smoothing spline (lambda > 0) was not checked at all: one weight moved by a millionth of
  // itself was read and applied. It misses its landmarks by s lambda_n w_i, and is held to that.
  for (const std::string fit :
       {"--lambda 1e-3", "--lambda 10", "--kernel biharmonic --lambda 1e-3",
        "--solver lu --lambda 1e-3", "--kernel wendland --support 0.5 --lambda 1e-3"}) {
    INFO(fit);
    REQUIRE(
        run_workspan("tps fit --source s.csv --target t.csv " + fit + " -o smooth.json", dir.path())
            .exit_code == 0);
    REQUIRE(run_workspan("apply smooth.json --in s.csv -o q.csv", dir.path()).exit_code == 0);
    nlohmann::json smooth = nlohmann::json::parse(read_text(dir / "smooth.json"));
    double& w = smooth["weights"][5][0].get_ref<double&>();
    w += 1e-6 * std::abs(w) + 1e-9;
    write_text(dir / "smooth-edited.json", smooth.dump());
    check_one_line(run_workspan("apply smooth-edited.json --in s.csv -o e.csv", dir.path()), 1,
                   "the tps map does not send its landmarks where its smoothing puts them");
    CHECK_FALSE(fs::exists(dir / "e.csv"));
  }
  // Points 1e11 m and 1e15 m away came out "inside" the slave boundary (the closest-point tests
  // cancel that far out) and --clamp kept them there.
  write_text(dir / "far.csv", "x,y,z\n0,0,1e11\n-1e15,0,0\n0,0,5e10\n");
  REQUIRE(run_workspan("apply radial.json --in far.csv -o c.csv --clamp", dir.path()).exit_code ==
          0);
  const Eigen::MatrixX3d clamped = workspan::read_point_file(dir / "c.csv").positions;
  CHECK(clamped.cwiseAbs().maxCoeff() < 1.0);  // on the mug's boundary, not 3e11 m out
  // A cloud of coordinates about 1e160: most squared neighbour distances overflow; it was
  // judged by the few that did not (82.7 % removed, "mean distance 0 m"), then refused. Its
  // distances are taken in a scaled frame now: it keeps the points of the same cloud in metres.
  const Eigen::MatrixX3d M = workspan::test::random_rows(300, 5, 1.0);
  const auto cloud = [&](int e) {
    std::string text = "x,y,z\n";
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      text += workspan::format_double(std::ldexp(M(i, 0), e)) + "," +
              workspan::format_double(std::ldexp(M(i, 1), e)) + "," +
              workspan::format_double(std::ldexp(M(i, 2), e)) + "\n";
    return text;
  };
  write_text(dir / "huge.csv", cloud(532));  // 1.4e160
  write_text(dir / "metres.csv", cloud(0));
  REQUIRE(run_workspan("filter --in huge.csv -o h.csv --sor 5,1", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("filter --in metres.csv -o m.csv --sor 5,1", dir.path()).exit_code == 0);
  const Eigen::MatrixX3d huge = workspan::read_point_file(dir / "h.csv").positions;
  const Eigen::MatrixX3d metres = workspan::read_point_file(dir / "m.csv").positions;
  REQUIRE(metres.rows() < M.rows());
  CHECK(workspan::test::same_bits(
      huge, metres.unaryExpr([](double x) { return std::ldexp(x, 532); }).eval()));
  // Distances beyond a double (the corners of a cube 3e308 m wide) are still refused.
  std::string corners = "x,y,z\n";
  for (int i = 0; i < 8; ++i)
    corners += std::string(i & 1 ? "" : "-") + "1.5e308," + (i & 2 ? "" : "-") + "1.5e308," +
               (i & 4 ? "" : "-") + "1.5e308\n";
  write_text(dir / "corners.csv", corners);
  check_one_line(run_workspan("filter --in corners.csv -o corners_f.csv --sor 2,1", dir.path()), 1,
                 "the distances between 8 of the 8 points and their neighbours overflow a double");
  CHECK_FALSE(fs::exists(dir / "corners_f.csv"));
}

TEST_CASE("cli hostile 3: an output folder that is a file or a loop of links says so",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "p.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n");
  write_text(dir / "afile", "");
  // Both were "folder ... does not exist; create it first".
  check_one_line(run_workspan("convert --in p.csv -o afile/o.csv", dir.path()), 1,
                 "folder 'afile' is not a folder (a file or a device is there)");
  fs::create_symlink("ldb", dir / "lda");
  fs::create_symlink("lda", dir / "ldb");
  check_one_line(run_workspan("convert --in p.csv -o lda/o.csv", dir.path()), 1,
                 "folder 'lda' cannot be reached (Too many levels of symbolic links)");
  check_one_line(run_workspan("convert --in p.csv -o none/o.csv", dir.path()), 1,
                 "folder 'none' does not exist; create it first");
  // An output that is itself a loop of links was replaced by a file, exit 0.
  fs::create_symlink("lb.csv", dir / "la.csv");
  fs::create_symlink("la.csv", dir / "lb.csv");
  check_one_line(run_workspan("convert --in p.csv -o la.csv", dir.path()), 1,
                 "cannot write 'la.csv': it is a loop of symbolic links");
  CHECK(fs::is_symlink(fs::symlink_status(dir / "la.csv")));
}

TEST_CASE("cli hostile 3 (third sweep): a hull far from the origin, a t column out of range",
          "[cli][hardening]") {
  ScratchDir dir;
  // The container demonstration moved 1e5 m along every axis: its hull's volume came out 7,000
  // times too large (the divergence theorem's terms about the origin cancelled).
  const workspan::PointSet demo =
      workspan::read_point_file(source_path("datasets/container_demo.csv"));
  std::string near = "x,y,z\n", far = "x,y,z\n", slow = "t,x,y,z\n";
  for (Eigen::Index i = 0; i < demo.positions.rows(); ++i) {
    const Eigen::RowVector3d p = demo.positions.row(i);
    const auto row = [](const Eigen::RowVector3d& v) {
      return workspan::format_double(v.x()) + "," + workspan::format_double(v.y()) + "," +
             workspan::format_double(v.z()) + "\n";
    };
    near += row(p);
    far += row(p + Eigen::RowVector3d::Constant(1e5));
    slow += workspan::format_double(double(i) * 1e300) + "," + row(p);
  }
  write_text(dir / "near.csv", near);
  write_text(dir / "far.csv", far);
  write_text(dir / "slow.csv", slow);
  for (const char* name : {"near", "far"}) {
    REQUIRE(run_workspan(std::string("boundary --method convex --in ") + name + ".csv -o " + name +
                             ".ply --report " + name + ".json",
                         dir.path())
                .exit_code == 0);
  }
  const double v_near =
      nlohmann::json::parse(read_text(dir / "near.json"))["volume_m3"].get<double>();
  const double v_far =
      nlohmann::json::parse(read_text(dir / "far.json"))["volume_m3"].get<double>();
  CHECK(v_far == Approx(v_near).epsilon(1e-6));
  // A t column of 1e300 s per sample was blamed on --rate, which was not given.
  check_one_line(run_workspan("map --master slow.csv --slave near.csv -o m.json", dir.path()), 1,
                 "'slow.csv': its t column gives a sample rate of 1e-300 Hz");
}

// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the fourth hostile-input sweep: each finding reproduced small, on
// the workspan binary.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>

#include "common/format.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "mesh/check.h"
#include "mesh/exact/measures.h"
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

const std::string kTetrahedron =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
// Closed and outward, but a sliver along the plane x + y + z = 1 of its bounding box: no point
// of a grid over that box is inside it.
const std::string kSliver =
    "OFF\n4 4 0\n1 0 0\n0 1 0\n0 0 1\n0.334 0.334 0.334\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n";

/// The shipped demonstration `name` (columns t,x,y,z) with its t column replaced by t(row).
template <class T>
std::string with_times(const std::string& name, T&& t) {
  std::istringstream in(read_text(source_path("datasets/" + name)));
  std::string line, out;
  std::getline(in, line);
  out = line + "\n";
  for (int row = 0; std::getline(in, line); ++row)
    out += workspan::format_double(t(row)) + line.substr(line.find(',')) + "\n";
  return out;
}

}  // namespace

TEST_CASE("cli hostile 4: a master sharpness too low for the hull says so and what passes",
          "[cli][hardening]") {
  ScratchDir dir;
  const std::string demos = "map --master " + quoted(source_path("datasets/container_demo.csv")) +
                            " --slave " + quoted(source_path("datasets/mug_demo.csv"));
  // Was "landmark pair 0 lies deep inside the master hull ...; cast them on the master
  // boundary": the landmarks were on it, the rounding of sharpness 1 far outside it.
  const auto r = run_workspan(demos + " --master-sharpness 1 -o m.json", dir.path());
  check_one_line(r, 1, "--master-sharpness 1 is too low for this master hull");
  CHECK_THAT(r.err, Contains("raise it to 2 or more") && !Contains("cast them on"));
  CHECK_FALSE(fs::exists(dir / "m.json"));
  CHECK(run_workspan(demos + " --master-sharpness 2 -o m.json", dir.path()).exit_code == 0);
}

TEST_CASE("cli hostile 4: a boundary without an interior point is named by its file",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "tet.off", kTetrahedron);
  write_text(dir / "sliver.off", kSliver);
  // "no interior point found for the landmark rays" named neither boundary nor file.
  check_one_line(
      run_workspan("landmarks --method fibonacci --master sliver.off --slave tet.off -o l.csv",
                   dir.path()),
      1, "the master boundary 'sliver.off': no interior point found for the landmark rays");
  check_one_line(run_workspan("landmarks --method fibonacci --master tet.off --slave sliver.off "
                              "--centre deepest -o l.csv",
                              dir.path()),
                 1, "the slave boundary 'sliver.off': no interior point found for the deepest");
  CHECK_FALSE(fs::exists(dir / "l.csv"));
}

TEST_CASE("cli hostile 4: map's advice for too few angle-matched pairs is its own --count",
          "[cli][hardening]") {
  ScratchDir dir;
  // It said "cast more rays (workspan landmarks --d, --count)": map has no --d, and d sets only
  // the paper's rays.
  const auto r =
      run_workspan("map --master " + quoted(source_path("datasets/container_demo.csv")) +
                       " --slave " + quoted(source_path("datasets/mug_demo.csv")) +
                       " --landmarks angle-matched --count 5 --model tps --allow-folds -o m.json",
                   dir.path());
  check_one_line(r, 1, "from 5 seed directions, the spline needs 5: ");
  CHECK_THAT(r.err, Contains("seed many (--count 100, as the presets do)"));
  CHECK_THAT(r.err, !Contains("--d"));
  CHECK_FALSE(fs::exists(dir / "m.json"));
}

TEST_CASE("cli hostile 4: a region mesh's name is quoted once", "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "tiny.off",
             "OFF\n4 4 0\n0 0 0\n0.001 0 0\n0 0.001 0\n0 0 0.001\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  write_text(dir / "sliver.off", kSliver);
  // "region 'region mesh 'tiny.off''" and "region mesh 'region mesh 'sliver.off''".
  const auto tiny =
      run_workspan("simulate --scenario mesh --region tiny.off --seed 1 -o s.csv", dir.path());
  check_one_line(tiny, 1, "region mesh 'tiny.off' is thinner than the stylus tip");
  const auto sliver =
      run_workspan("simulate --scenario mesh --region sliver.off --seed 1 -o s.csv", dir.path());
  check_one_line(sliver, 1, "region mesh 'sliver.off' is too thin for a ");
  for (const std::string& err : {tiny.err, sliver.err}) CHECK_THAT(err, !Contains("'region"));
  CHECK_FALSE(fs::exists(dir / "s.csv"));
  // An object of the shipped scenarios keeps its name and its flag.
  check_one_line(
      run_workspan("simulate --scenario mug --seed 1 --dimensions 0.001,0.001 -o s.csv",
                   dir.path()),
      1,
      "region 'mug' is thinner than the stylus tip and its tremor (4.41 mm across); check its "
      "size in metres (--dimensions)");
}

TEST_CASE("cli hostile 4: an export folder that is a dangling link says so", "[cli][hardening]") {
  ScratchDir dir;
  const std::string demos = "map --master " + quoted(source_path("datasets/container_demo.csv")) +
                            " --slave " + quoted(source_path("datasets/mug_demo.csv")) +
                            " -o m.json --export ";
  fs::create_symlink("nowhere", dir / "dangling");
  // It said "cannot create export folder 'dangling': File exists".
  check_one_line(run_workspan(demos + "dangling", dir.path()), 1,
                 "cannot create export folder 'dangling': it is a symbolic link to 'nowhere', "
                 "which does not exist (a dangling link); remove the link or name another folder");
  check_one_line(run_workspan(demos + "dangling/sub", dir.path()), 1,
                 "folder 'dangling': it is a symbolic link to 'nowhere'");
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  check_one_line(run_workspan(demos + "loop_a", dir.path()), 1,
                 "cannot create export folder 'loop_a': it is a loop of symbolic links");
  CHECK(fs::is_symlink(fs::symlink_status(dir / "dangling")));
  CHECK_FALSE(fs::exists(fs::symlink_status(dir / "nowhere")));
  CHECK_FALSE(fs::exists(dir / "m.json"));
  // Other reasons keep their advice.
  write_text(dir / "afile", "");
  check_one_line(run_workspan(demos + "afile/sub", dir.path()), 1,
                 "cannot create export folder 'afile/sub': Not a directory; name a folder you "
                 "can write to");
}

TEST_CASE("cli hostile 4: a t column that runs backwards or stands still gives no rate",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "back.csv",
             with_times("container_demo.csv", [](int row) { return (4499 - row) / 100.0; }));
  write_text(dir / "swap.csv", with_times("container_demo.csv", [](int row) {
               return (row == 7 ? 8 : row == 8 ? 7 : row) / 100.0;
             }));
  write_text(dir / "still.csv", with_times("container_demo.csv", [](int) { return 0.0; }));
  const std::string slave = " --slave " + quoted(source_path("datasets/mug_demo.csv"));
  // Each was mapped at 1000 Hz, silently (the recording is 100 Hz).
  check_one_line(run_workspan("map --master back.csv" + slave + " -o m.json", dir.path()), 1,
                 "'back.csv': its t column decreases at sample 2 (t = 44.98 s after 44.99 s); "
                 "give the samples in the order they were recorded, or the rate with --rate");
  check_one_line(run_workspan("map --master swap.csv" + slave + " -o m.json", dir.path()), 1,
                 "'swap.csv': its t column decreases at sample 9 (t = 0.07 s after 0.08 s)");
  check_one_line(run_workspan("map --master still.csv" + slave + " -o m.json", dir.path()), 1,
                 "'still.csv': its t column gives no sample rate (t is 0 s at all 4500 samples); "
                 "give t in seconds, or the rate with --rate");
  CHECK_FALSE(fs::exists(dir / "m.json"));
  // --rate is the way round, and gives the map of the recording in order.
  REQUIRE(run_workspan("map --master back.csv" + slave + " --rate 100 -o back.json", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master " + quoted(source_path("datasets/container_demo.csv")) +
                           slave + " -o ordered.json",
                       dir.path())
              .exit_code == 0);
  CHECK(read_text(dir / "back.json") == read_text(dir / "ordered.json"));
}

TEST_CASE("cli hostile 4: a t column that stands still says how often, not 'most'",
          "[cli][hardening]") {
  ScratchDir dir;
  // Every value twice: t stands still between half the pairs of samples (the median step is
  // 0), which was called "t does not advance between most samples".
  write_text(dir / "twice.csv",
             with_times("container_demo.csv", [](int row) { return (row / 2) / 100.0; }));
  // Two thirds of the pairs.
  write_text(dir / "thrice.csv",
             with_times("container_demo.csv", [](int row) { return (row / 3) / 100.0; }));
  const std::string slave = " --slave " + quoted(source_path("datasets/mug_demo.csv"));
  check_one_line(run_workspan("map --master twice.csv" + slave + " -o m.json", dir.path()), 1,
                 "'twice.csv': its t column gives no sample rate (t stands still between 2250 "
                 "of the 4499 pairs of consecutive samples (50.0 %), so the median step is 0); "
                 "give t in seconds, or the rate with --rate\n");
  check_one_line(run_workspan("map --master thrice.csv" + slave + " -o m.json", dir.path()), 1,
                 "(t stands still between 3000 of the 4499 pairs of consecutive samples (66.7 %), "
                 "so the median step is 0)");
  CHECK_FALSE(fs::exists(dir / "m.json"));
}

TEST_CASE("cli hostile 4: slices of a pyramid's 5 corners is a closed outward prism",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "apex_up.csv", "x,y,z\n0,0,1\n-1,-1,0\n1,-1,0\n1,1,0\n-1,1,0\n");
  write_text(dir / "apex_down.csv",
             "x,y,z\n0,0,0\n-0.1,-0.1,0.1\n0.1,-0.1,0.1\n0.1,0.1,0.1\n"
             "-0.1,0.1,0.1\n");
  for (const std::string name : {"apex_up", "apex_down"}) {
    INFO(name);
    // The apex alone in its band was skipped and the base's polygon stacked on itself: a flat
    // prism, refused as "oriented inward (negative volume)".
    REQUIRE(run_workspan("boundary --method slices --in " + name + ".csv -o " + name + ".ply",
                         dir.path())
                .exit_code == 0);
    const workspan::TriangleMesh mesh = workspan::read_mesh(dir / (name + ".ply"));
    CHECK(workspan::check_mesh(mesh).ok());
    // The prism of every sample: what one band over the whole height gives.
    const double side = name == "apex_up" ? 2.0 : 0.2, height = name == "apex_up" ? 1.0 : 0.1;
    CHECK(workspan::volume(mesh) == Approx(side * side * height).epsilon(1e-12));
    REQUIRE(run_workspan("boundary --method slices --slice-thickness 2 --in " + name +
                             ".csv -o one_band.ply",
                         dir.path())
                .exit_code == 0);
    CHECK(read_text(dir / (name + ".ply")) == read_text(dir / "one_band.ply"));
  }
  // A thickness given is kept: the same flat stack is refused for what it is.
  check_one_line(run_workspan("boundary --method slices --slice-thickness 0.3 --in apex_up.csv "
                              "-o thin.ply",
                              dir.path()),
                 1,
                 "slice thickness 0.3 m leaves one band that holds 3 non-collinear samples, and "
                 "they all lie at the height 0 m: the boundary would be flat; use a larger "
                 "--slice-thickness (1 m puts every sample in one band) or another --method");
  CHECK_FALSE(fs::exists(dir / "thin.ply"));
}

TEST_CASE("cli hostile 4: --seed with spaces or other spellings is a usage error",
          "[cli][hardening]") {
  ScratchDir dir;
  // '  5' was exit 1 ("is not a whole number from 0 to ..."); '--count   5' and every other
  // number flag's misspelling are usage errors.
  for (const char* seed : {"'  5'", "' 5 '", "5x", "0x10", "99999999999999999999"}) {
    INFO(seed);
    check_one_line(run_workspan(std::string("simulate --scenario mug --seed ") + seed +
                                    " --duration 1 -o s.csv",
                                dir.path()),
                   2, "--seed");
  }
  check_one_line(
      run_workspan("simulate --scenario mug --seed 1 --duration '  5' -o s.csv", dir.path()), 2,
      "--duration");
  // A negative seed is a number out of the flag's range: a bad value, as before.
  check_one_line(
      run_workspan("simulate --scenario mug --seed -1 --duration 1 -o s.csv", dir.path()), 1,
      "--seed -1 is not a whole number from 0 to 18446744073709551615");
  CHECK_FALSE(fs::exists(dir / "s.csv"));
  CHECK(run_workspan("simulate --scenario mug --seed 5 --duration 1 -o s.csv", dir.path())
            .exit_code == 0);
}

TEST_CASE("cli hostile 4: an output through a link is written in the format of the name given",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "tet.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n");
  REQUIRE(run_workspan("convert --in tet.csv -o plain.csv", dir.path()).exit_code == 0);
  // A dangling link to a name without an extension: it said "unknown point file extension
  // '.partial-PID-0'", the temporary's name. To an existing file, and to a name with another
  // extension, the format came from the target's name too ("'.bak'", or PLY into link3.csv).
  fs::create_symlink("target", dir / "link.csv");
  write_text(dir / "existing", "old");
  fs::create_symlink("existing", dir / "link2.csv");
  fs::create_symlink("data.ply", dir / "link3.csv");
  fs::create_symlink("data.bak", dir / "link4.csv");
  for (const char* link : {"link.csv", "link2.csv", "link3.csv", "link4.csv"}) {
    INFO(link);
    const auto r = run_workspan(std::string("convert --in tet.csv -o ") + link, dir.path());
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.err, !Contains("partial"));
    CHECK(fs::is_symlink(fs::symlink_status(dir / link)));
    CHECK(read_text(dir / link) == read_text(dir / "plain.csv"));  // CSV, read through the link
  }
  for (const char* target : {"target", "existing", "data.ply", "data.bak"})
    CHECK(read_text(dir / target) == read_text(dir / "plain.csv"));
  // The name given is still what is checked: a link named .bak is refused, whatever it leads to.
  fs::create_symlink("t.csv", dir / "link.bak");
  check_one_line(run_workspan("convert --in tet.csv -o link.bak", dir.path()), 1,
                 "cannot write 'link.bak': unknown point file extension");
  CHECK_FALSE(fs::exists(dir / "t.csv"));
}

TEST_CASE("cli hostile 4: --c-theta and --c-phi are angles within one turn", "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "tet.off", kTetrahedron);
  const std::string landmarks = "landmarks --method paper-rays --master tet.off --slave tet.off ";
  // 1e308 gave 90 of the 100 rays as repeats, and exit 0.
  check_one_line(run_workspan(landmarks + "--c-theta 1e308 -o l.csv", dir.path()), 1,
                 "--c-theta 1e+308 is not an angle within one turn: eq. 11 adds it to the angles "
                 "2 pi k / d, so c and c + 2 pi cast the same rays; give it in radians, between "
                 "-2 pi and 2 pi exclusive (the default is 0.1)");
  check_one_line(run_workspan(landmarks + "--c-phi -7 -o l.csv", dir.path()), 1,
                 "--c-phi -7 is not an angle within one turn");
  CHECK_FALSE(fs::exists(dir / "l.csv"));
}

TEST_CASE("cli hostile 4: filter --sor keeps the same points of a cloud at 1e155 m or 1e-300 m",
          "[cli][hardening]") {
  ScratchDir dir;
  const Eigen::MatrixX3d P = workspan::test::random_rows(300, 1, 1.0);
  const auto write_scaled = [&](const std::string& name, int e) {
    std::string text = "x,y,z\n";
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      for (int c = 0; c < 3; ++c)
        text += workspan::format_double(std::ldexp(P(i, c), e)) + (c < 2 ? "," : "\n");
    write_text(dir / name, text);
  };
  write_scaled("metres.csv", 0);
  const auto metres = run_workspan("filter --in metres.csv -o metres_f.csv --sor 5,1", dir.path());
  REQUIRE(metres.exit_code == 0);
  const Eigen::MatrixX3d kept = workspan::read_point_file(dir / "metres_f.csv").positions;
  REQUIRE(kept.rows() < P.rows());
  const std::string removed = "removed " + std::to_string(P.rows() - kept.rows()) + " of 300";
  // 2^513 (2.7e154 m): some squared distances overflowed and their points went as if
  // infinitely far; 2^516: most did, and the cloud was refused; 2^-997 (2e-300 m): every
  // square was 0, "mean distance 0 m", and nothing went.
  for (const int e : {513, 516, -997}) {
    INFO("scaled by 2^" << e);
    write_scaled("scaled.csv", e);
    const auto r = run_workspan("filter --in scaled.csv -o scaled_f.csv --sor 5,1", dir.path());
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Contains(removed) && !Contains("mean distance 0 m"));
    const Eigen::MatrixX3d scaled = workspan::read_point_file(dir / "scaled_f.csv").positions;
    CHECK(workspan::test::same_bits(
        scaled, kept.unaryExpr([e](double x) { return std::ldexp(x, e); }).eval()));
  }
}

TEST_CASE("cli hostile 4: --help says why more angle-matched seeds can give fewer pairs",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario shoulder --seed 1 -o m.csv", dir.path()).exit_code ==
          0);
  REQUIRE(run_workspan("simulate --scenario pot --seed 2 -o s.csv", dir.path()).exit_code == 0);
  // By design, not a fault: a seed pairs only where both convex hulls have a vertex within 15
  // degrees of it (about 1 in 10 here), and the seeds of 9 are other directions than those of
  // 8, so 8 seeds give 3 pairs and 9 give 1. Nothing said so.
  const std::string map = "map --master m.csv --slave s.csv --landmarks angle-matched --count ";
  check_one_line(run_workspan(map + "8 -o m.json", dir.path()), 1,
                 "only 3 landmark pairs from 8 seed directions");
  check_one_line(run_workspan(map + "9 -o m.json", dir.path()), 1,
                 "only 1 landmark pairs from 9 seed directions");
  CHECK_FALSE(fs::exists(dir / "m.json"));
  const std::string why = "pairs only where both boundaries have a vertex within 15 degrees of it";
  for (const char* command : {"map", "landmarks"}) {
    INFO(command);
    const auto help = run_workspan(std::string(command) + " --help", dir.path());
    REQUIRE(help.exit_code == 0);
    CHECK_THAT(help.out, Contains(why) && Contains("a few seeds give few pairs, not always more"));
  }
}

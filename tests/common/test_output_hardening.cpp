// SPDX-License-Identifier: GPL-3.0-or-later
// Outputs under hostile conditions (issue 14): a full disk (/dev/full) fails every writer
// with an error instead of a signal or an empty file; outputs are compared by file identity.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "support/support.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::ScratchDir;

namespace {

PointSet some_points(int n) {
  PointSet s;
  s.positions = workspan::test::random_points(n, 7);
  s.extra_names = {"t"};
  s.extra = Eigen::MatrixXd::Constant(n, 1, 0.25);
  return s;
}

}  // namespace

TEST_CASE("output: every writer fails on a full disk with an error, not a signal",
          "[common][output][hardening]") {
  const std::filesystem::path full = "/dev/full";
  REQUIRE(std::filesystem::exists(full));
  // PCL's PCD writer wrote through a memory map and died of SIGBUS on a full disk.
  for (const char* ext : {".pcd", ".csv", ".xyz", ".ply"}) {
    INFO(ext);
    // The writers pick the format by extension: a symlink with that extension to /dev/full.
    ScratchDir dir;
    const auto link = dir / (std::string("full") + ext);
    std::filesystem::create_symlink(full, link);
    CHECK_THROWS_AS(write_point_file(link, some_points(20000)), InputError);
    CHECK_THROWS_AS(write_point_file(link, some_points(3), {.binary_ply = true}), InputError);
  }
  CHECK_THROWS_AS(write_text_file(full, std::string(100, 'x')), InputError);
  CHECK_THROWS_AS(write_csv(full, {"a"}, Eigen::MatrixXd::Ones(3, 1)), InputError);
  TriangleMesh m;
  m.V = Eigen::MatrixXd::Identity(3, 3);
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  CHECK_THROWS_AS(write_mesh_ply(full, m), InputError);
}

TEST_CASE("output: the PCD writer's files read back exactly", "[common][output][hardening]") {
  ScratchDir dir;
  const PointSet s = some_points(500);
  write_point_file(dir / "p.pcd", s);
  const PointSet r = read_point_file(dir / "p.pcd");
  CHECK(workspan::test::same_bits(r.positions, s.positions));
  REQUIRE(r.extra_names == s.extra_names);
  CHECK(workspan::test::same_bits(r.extra, s.extra));
}

TEST_CASE("output: one file named two ways is refused; symlinks stay, devices are refused",
          "[common][output][hardening]") {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "real");
  std::filesystem::create_directory_symlink(dir / "real", dir / "alias");
  std::filesystem::create_symlink("b.ply", dir / "link.ply");  // dangling until b.ply exists
  const auto twice = [&](const std::filesystem::path& a, const std::filesystem::path& b) {
    OutputTransaction tx;
    tx.stage(a);
    return tx.stage(b);
  };
  CHECK_THROWS_WITH(twice(dir / "b.ply", dir / "." / "b.ply"), Contains("same file"));
  CHECK_THROWS_WITH(twice(dir / "b.ply", dir / "real" / ".." / "b.ply"), Contains("same file"));
  CHECK_THROWS_WITH(twice(dir / "real/x.csv", dir / "alias/x.csv"), Contains("same file"));
  CHECK_THROWS_WITH(twice(dir / "b.ply", dir / "link.ply"), Contains("same file"));
  CHECK_NOTHROW(twice(dir / "b.ply", dir / "c.ply"));
  {
    OutputTransaction tx;
    CHECK_THROWS_WITH(tx.stage("/dev/null"), Contains("device"));
  }
  // Writing through a symlink replaces its target and keeps the link.
  {
    OutputTransaction tx;
    std::ofstream(tx.stage(dir / "link.ply")) << "through";
    tx.commit();
  }
  CHECK(std::filesystem::is_symlink(dir / "link.ply"));
  CHECK(workspan::test::read_text(dir / "b.ply") == "through");
  // A 250-character name is valid; its temporary name must be too.
  const std::string name = std::string(246, 'n') + ".csv";
  {
    OutputTransaction tx;
    const auto staged = tx.stage(dir / name);
    CHECK(staged.filename().string().size() <= 255);
    std::ofstream(staged) << "long";
    tx.commit();
  }
  CHECK(workspan::test::read_text(dir / name) == "long");
}

TEST_CASE("output: temporaries left by a killed run are removed by the next one",
          "[common][output][hardening]") {
  ScratchDir dir;
  // PID 2147483000 exceeds any pid_max: that process does not exist.
  workspan::test::write_text(dir / ".out.partial-2147483000-0.csv", "half");
  // A live process's temporary (ours) and other hidden files stay.
  const std::string live = ".out.partial-" + std::to_string(::getpid()) + "-999.csv";
  workspan::test::write_text(dir / live, "busy");
  workspan::test::write_text(dir / ".other.partial-2147483000-0.csv", "not ours");
  {
    OutputTransaction tx;
    std::ofstream(tx.stage(dir / "out.csv")) << "whole";
    tx.commit();
  }
  CHECK_FALSE(std::filesystem::exists(dir / ".out.partial-2147483000-0.csv"));
  CHECK(std::filesystem::exists(dir / live));
  CHECK(std::filesystem::exists(dir / ".other.partial-2147483000-0.csv"));
  CHECK(workspan::test::read_text(dir / "out.csv") == "whole");
}

TEST_CASE("output: the temporary of a run killed a moment ago, not yet reaped, is removed",
          "[common][output][hardening]") {
  ScratchDir dir;
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) ::_exit(0);
  // The child has exited and is not reaped: a zombie, which kill(pid, 0) still finds.
  const std::string stat = "/proc/" + std::to_string(child) + "/stat";
  bool zombie = false;
  for (int i = 0; i < 500 && !zombie; ++i) {
    std::string line;
    std::getline(std::ifstream(stat) >> std::ws, line);
    zombie = line.find(") Z ") != std::string::npos;
    if (!zombie) ::usleep(2000);
  }
  REQUIRE(zombie);
  const std::string stale = ".out.partial-" + std::to_string(child) + "-0.csv";
  workspan::test::write_text(dir / stale, "half");
  {
    OutputTransaction tx;
    std::ofstream(tx.stage(dir / "out.csv")) << "whole";
    tx.commit();
  }
  CHECK_FALSE(std::filesystem::exists(dir / stale));
  int status = 0;
  ::waitpid(child, &status, 0);
}

TEST_CASE("output: a signal removes a temporary whose path is longer than PATH_MAX",
          "[common][output][hardening]") {
  ScratchDir dir;
  // 22 folders of 200 bytes below dir: the temporary's absolute path is over 4096 bytes, which
  // the signal handler's list did not hold (a SIGTERM left .o.partial-PID-0.ply there).
  const std::string level(200, 'd');
  const auto descend = [&] {  // in a child: into the deepest folder, making the missing ones
    if (::chdir(dir.path().c_str()) != 0) ::_exit(90);
    for (int i = 0; i < 22; ++i) {
      ::mkdir(level.c_str(), 0755);
      if (::chdir(level.c_str()) != 0) ::_exit(91);
    }
  };
  const pid_t writer = ::fork();
  REQUIRE(writer >= 0);
  if (writer == 0) {
    descend();
    OutputTransaction tx;
    std::ofstream(tx.stage("o.csv")) << "half";
    ::raise(SIGUSR1);
    ::_exit(92);
  }
  int status = 0;
  ::waitpid(writer, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGUSR1);
  const pid_t counter = ::fork();  // exits with the number of entries in the deepest folder
  REQUIRE(counter >= 0);
  if (counter == 0) {
    descend();
    int entries = 0;
    for (auto it = std::filesystem::directory_iterator(".");
         it != std::filesystem::directory_iterator(); ++it)
      ++entries;
    ::_exit(entries);
  }
  ::waitpid(counter, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  // std::filesystem::remove_all stops at ENAMETOOLONG; rm walks by descriptors.
  CHECK(std::system(("rm -rf '" + (dir / level).string() + "'").c_str()) == 0);
}

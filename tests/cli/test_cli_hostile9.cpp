// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the ninth hostile-input sweep: each finding reproduced small, on
// the workspan binary.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include "support/cli_checks.h"
#include "support/support.h"

using workspan::test::check_one_line;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

/// The names in `dir`, hidden ones included.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A file size limit (ulimit -f) for the processes started while it lives.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    rlimit limit = old_;
    limit.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &old_); }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
};

}  // namespace

TEST_CASE("cli hostile 9: a write past ulimit -f is an error that leaves no file",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 10 -o m.csv", dir.path())
              .exit_code == 0);
  REQUIRE(fs::file_size(dir / "m.csv") > 200000);
  // Was: killed by SIGXFSZ (exit 153) with .o.partial-PID-0.csv left beside m.csv.
  for (const std::string out : {"o.csv", "o.ply"}) {
    INFO(out);
    workspan::test::RunResult r;
    {
      const FileSizeLimit limit(64 * 1024);
      r = run_workspan("convert --in m.csv -o " + out, dir.path());
    }
    check_one_line(r, 1, "cannot write '" + out + "'");
    CHECK(names_in(dir.path()) == std::vector<std::string>{"m.csv"});
  }
}

TEST_CASE("cli hostile 9: SIGUSR1 or SIGALRM in the middle of map --export leaves no folder",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario wrist --seed 1 -o m.csv", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("simulate --scenario pot --seed 2 -o s.csv", dir.path()).exit_code == 0);
  // Only SIGINT, SIGTERM and SIGHUP removed what the command had made: these left exp/.
  for (const int sig : {SIGUSR1, SIGALRM}) {
    INFO(sig);
    const pid_t pid = workspan::test::start_workspan(
        dir.path(),
        {"map", "--master", "m.csv", "--slave", "s.csv", "-o", "o.json", "--export", "exp/deep"});
    REQUIRE(pid > 0);
    bool seen = false;
    for (int i = 0; i < 30000 && !seen; ++i) {
      seen = fs::exists(dir / "exp" / "deep");
      if (!seen) ::usleep(1000);
    }
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(seen);
    if (WIFSIGNALED(status)) {  // interrupted: nothing of it stays
      CHECK(WTERMSIG(status) == sig);
      CHECK(names_in(dir.path()) == std::vector<std::string>{"m.csv", "s.csv"});
    } else {  // the map was done before the signal came: all of it stays
      CHECK(fs::exists(dir / "o.json"));
    }
    std::error_code ignored;
    fs::remove_all(dir / "exp", ignored);
    fs::remove(dir / "o.json", ignored);
  }
}

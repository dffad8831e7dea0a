// SPDX-License-Identifier: GPL-3.0-or-later
// workspan bench: run every benchmark built beside this executable (bin/workspan_bench_*).
// The benchmarks are separate programs because they link peers (VTK) that the command line
// must not depend on; each writes <name>.csv and <name>.md into the output folder.
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "cli/command.h"
#include "common/error.h"

namespace workspan::cli {
namespace {

namespace fs = std::filesystem;

struct BenchOptions {
  bool quick = false;
  std::string out = "results/bench";
  std::vector<std::string> only;
};

std::vector<fs::path> find_benchmarks() {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(self.parent_path())) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("workspan_bench_", 0) == 0 && entry.is_regular_file())
      found.push_back(entry.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

// The benchmark running, for the handler below (0: none), and the handlers it replaced.
std::atomic<pid_t> g_benchmark{0};
struct sigaction g_replaced[NSIG];

// SIGINT, SIGTERM or SIGHUP to `workspan bench`: the benchmark gets SIGTERM and is waited for
// (it ends its own peers and removes its scratch folders, bench_support/interrupt.h), then this
// process dies by the signal (through the handler this one replaced, workspan's own, which
// removes the --out folder it made: common/output.h); before, it died at once and the
// benchmark's cleanup ran after it.
extern "C" void end_benchmark(int sig) {
  if (const pid_t pid = g_benchmark.load(); pid > 0) {
    ::kill(pid, SIGTERM);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  const struct sigaction& before = g_replaced[sig];
  if ((before.sa_flags & SA_SIGINFO) == 0 && before.sa_handler != SIG_DFL &&
      before.sa_handler != SIG_IGN && before.sa_handler != end_benchmark)
    before.sa_handler(sig);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_end_benchmark() {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN ||
        old.sa_handler == end_benchmark)
      continue;
    g_replaced[sig] = old;
    struct sigaction sa {};
    sa.sa_handler = end_benchmark;
    sigemptyset(&sa.sa_mask);
    for (const int other : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&sa.sa_mask, other);
    ::sigaction(sig, &sa, nullptr);
  }
}

int run_program(const fs::path& program, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string name = program.string();
  argv.push_back(name.data());
  std::vector<std::string> copies = args;
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  install_end_benchmark();
  // The signals wait while the child starts, so that the handler knows it once it exists.
  sigset_t ending, before;
  sigemptyset(&ending);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&ending, sig);
  ::sigprocmask(SIG_BLOCK, &ending, &before);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::sigprocmask(SIG_SETMASK, &before, nullptr);
    throw ComputeError("cannot start '" + name + "': fork failed");
  }
  if (pid == 0) {
    ::sigprocmask(SIG_SETMASK, &before, nullptr);  // execv then resets the handlers
    // The benchmark ends with this process: a SIGTERM or SIGHUP that ended `workspan bench`
    // left it running, and it went on to write its tables into --out after the command was gone.
    // SIGTERM lets it remove its staged tables (common/output.h) on the way out.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);  // this process died before the prctl
    ::execv(name.c_str(), argv.data());
    ::_exit(127);
  }
  g_benchmark.store(pid);
  ::sigprocmask(SIG_SETMASK, &before, nullptr);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  g_benchmark.store(0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void run_bench(const BenchOptions& o) {
  check_output_folder("--out", o.out);  // a bad --out is named first, whatever else is missing
  const std::vector<fs::path> benchmarks = find_benchmarks();
  if (benchmarks.empty()) {
    throw InputError(
        "no benchmark programs (workspan_bench_*) beside this workspan; build with "
        "-DWORKSPAN_BUILD_BENCH=ON (the default)");
  }
  std::string names;
  for (const fs::path& b : benchmarks)
    names += (names.empty() ? "" : ", ") +
             b.filename().string().substr(std::string("workspan_bench_").size());
  for (const std::string& wanted : o.only) {
    if (std::none_of(benchmarks.begin(), benchmarks.end(), [&](const fs::path& b) {
          return b.filename().string() == "workspan_bench_" + wanted;
        }))
      throw InputError("--only '" + wanted + "': no such benchmark; the benchmarks are " + names);
  }
  create_output_folder("--out", o.out);
  int ran = 0;
  for (const fs::path& b : benchmarks) {
    const std::string name = b.filename().string().substr(std::string("workspan_bench_").size());
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), name) == o.only.end()) continue;
    std::vector<std::string> args = {"--out", o.out};
    if (o.quick) args.push_back("--quick");
    std::cout << "bench: " << name << std::endl;
    const int code = run_program(b, args);
    if (code != 0) {
      throw ComputeError("benchmark '" + name + "' failed with exit status " +
                         std::to_string(code) + "; run " + b.string() + " --out " + o.out +
                         " to see why");
    }
    // Each writes <name>.csv and <name>.md: a benchmark whose table did not reach the disk (a
    // full one) has not run, whatever its exit status said.
    for (const char* ext : {".csv", ".md"}) {
      const fs::path table = fs::path(o.out) / (name + ext);
      std::error_code ec;
      if (!fs::is_regular_file(table, ec) || fs::file_size(table, ec) == 0 || ec) {
        for (const char* other : {".csv", ".md"}) {  // no empty table left behind
          const fs::path t = fs::path(o.out) / (name + other);
          std::error_code ignored;
          if (fs::is_regular_file(t, ignored) && fs::file_size(t, ignored) == 0)
            fs::remove(t, ignored);
        }
        throw ComputeError("benchmark '" + name + "' left " + table.string() +
                           " missing or empty; check the free space of " + o.out);
      }
    }
    ++ran;
  }
  std::cout << "bench: ran " << ran << " benchmark" << (ran == 1 ? "" : "s") << " into " << o.out
            << "\n";
}

void add_bench(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd =
      app.add_subcommand("bench", "run the benchmarks beside their peers into results/bench/");
  cmd->add_flag("--quick", opts->quick, "small sizes only (a smoke run)");
  cmd->add_option("--out", opts->out, "output folder")->capture_default_str();
  cmd->add_option("--only", opts->only, "run only these benchmarks (e.g. spline boundary filters)");
  cmd->callback([opts] { run_bench(*opts); });
}

const CommandRegistration bench_registration{850, &add_bench};

}  // namespace
}  // namespace workspan::cli

// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/peer.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "bench_support/interrupt.h"
#include "common/format.h"

extern char** environ;

namespace workspan::bench {
namespace {

using Clock = std::chrono::steady_clock;

// Milliseconds left before `deadline` for poll (-1: no deadline), at least 0.
int poll_ms(bool limited, Clock::time_point deadline) {
  if (!limited) return -1;
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return static_cast<int>(std::clamp<long long>(left, 0, 1 << 30));
}

// A file descriptor closed when it goes out of scope.
struct Fd {
  int fd = -1;
  ~Fd() { reset(); }
  void reset() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

// Reads `from` into `out` until end of file or the deadline; false at the deadline.
bool read_all(int from, std::string& out, bool limited, Clock::time_point deadline) {
  char buf[65536];
  for (;;) {
    pollfd p{from, POLLIN, 0};
    const int ready = ::poll(&p, 1, poll_ms(limited, deadline));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) return false;
    const ssize_t n = ::read(from, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return true;
    out.append(buf, static_cast<std::size_t>(n));
  }
}

// Waits for `pid` to exit until the deadline; its wait status, or nothing at the deadline.
bool wait_for(pid_t pid, int& status, bool limited, Clock::time_point deadline) {
  if (limited) {
    // A pidfd becomes readable when the process exits (Linux 5.3); without one, poll waitpid.
#ifdef SYS_pidfd_open
    Fd pidfd{static_cast<int>(::syscall(SYS_pidfd_open, pid, 0))};
#else
    Fd pidfd;
#endif
    for (;;) {
      const pid_t done = ::waitpid(pid, &status, WNOHANG);
      if (done == pid) return true;
      if (done < 0 && errno != EINTR) return true;  // not our child any more: nothing to wait for
      const int ms = poll_ms(true, deadline);
      if (ms == 0) return false;
      if (pidfd.fd >= 0) {
        pollfd p{pidfd.fd, POLLIN, 0};
        ::poll(&p, 1, ms);
      } else {
        ::usleep(1000);
      }
    }
  }
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return true;
  return true;
}

}  // namespace

std::string command_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    const bool plain = !a.empty() && a.find_first_of(" \t\n'\"\\$") == std::string::npos;
    line += plain ? a : "'" + a + "'";
  }
  return line;
}

PeerResult run_peer(const std::vector<std::string>& argv, const PeerOptions& options) {
  PeerResult r;
  if (argv.empty()) {
    r.error = "no peer to run";
    return r;
  }
  const std::string name = command_line(argv);
  Fd read_end, write_end;
  if (!options.discard_stdout) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      r.error = "cannot run " + name + ": pipe: " + std::strerror(errno);
      return r;
    }
    read_end.fd = fds[0];
    write_end.fd = fds[1];
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (options.discard_stdout) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  } else {
    posix_spawn_file_actions_adddup2(&actions, write_end.fd, 1);
  }
  if (options.stderr_to == PeerOptions::Stderr::Merge) {
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  } else if (options.stderr_to == PeerOptions::Stderr::Discard) {
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  std::vector<char*> args;
  std::vector<std::string> copies = argv;
  for (std::string& a : copies) args.push_back(a.data());
  args.push_back(nullptr);
  // The peer is noted for the signal handler (interrupt.h) before a signal can end this process:
  // the signals that end it wait while it starts; the peer starts with the mask as it was.
  sigset_t ending, before;
  sigemptyset(&ending);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&ending, sig);
  ::pthread_sigmask(SIG_BLOCK, &ending, &before);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setsigmask(&attributes, &before);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int spawned = ::posix_spawn(&pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  struct Noted {
    int slot;
    ~Noted() { forget_peer(slot); }
  } noted{spawned == 0 ? note_peer(pid) : -1};
  ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
  write_end.reset();  // the peer holds the only write end: end of file when it exits
  if (spawned != 0) {
    r.error = "cannot start " + argv[0] + ": " + std::strerror(spawned) + " (to run " + name + ")";
    return r;
  }
  const bool limited = options.timeout > 0.0;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(limited ? options.timeout : 0.0));
  bool in_time = read_end.fd < 0 || read_all(read_end.fd, r.out, limited, deadline);
  int status = 0;
  if (in_time) in_time = wait_for(pid, status, limited, deadline);
  if (!in_time) {
    ::kill(pid, SIGKILL);
    wait_for(pid, status, false, deadline);
    r.timed_out = true;
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (r.timed_out) {
    r.error = name + " did not finish within " + format_g(options.timeout, 6) + " s (killed)";
  } else if (WIFSIGNALED(status)) {
    r.error = name + " was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
              strsignal(WTERMSIG(status)) + ")";
  } else if (r.status != 0) {
    r.error = name + " exited with status " + std::to_string(r.status);
  }
  return r;
}

bool python_can_import(const std::string& module) {
  PeerOptions o;
  o.discard_stdout = true;
  o.stderr_to = PeerOptions::Stderr::Discard;
  o.timeout = 120.0;
  return run_peer({kPython, "-c", "import " + module}, o).ok();
}

}  // namespace workspan::bench

// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/interrupt.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <mutex>
#include <string>
#include <vector>

namespace workspan::bench {
namespace {

// Fixed storage and atomics only: the handler may touch nothing else.
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
std::atomic<pid_t> g_peers[kSlots];
std::atomic<int> g_scratch_used[kSlots];  // 0 free, 2 being written, 1 noted
char g_scratch[kSlots][kPathBytes];

// The levels make_out_folder made, outermost first: removed by the handler when empty.
constexpr int kMadeSlots = 16;
char g_made[kMadeSlots][kPathBytes];
std::atomic<int> g_made_count{0};

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
struct sigaction g_previous[NSIG];
std::mutex g_install;

void sleep_ms(long ms) {
  timespec t{0, ms * 1000000L};
  while (::nanosleep(&t, &t) != 0 && errno == EINTR) {
  }
}

// The entries of an open folder, removed (folders depth first), in passes until a pass removes
// nothing (a removal while reading may make the listing skip an entry).
void remove_contents(int folder, int depth) {
  struct Entry {  // struct linux_dirent64
    unsigned long long ino;
    long long off;
    unsigned short reclen;
    unsigned char type;
    char name[1];
  };
  alignas(8) char buffer[2048];
  for (int pass = 0; pass < 64; ++pass) {
    bool removed = false;
    ::lseek(folder, 0, SEEK_SET);
    for (;;) {
      const long n = ::syscall(SYS_getdents64, folder, buffer, sizeof buffer);
      if (n <= 0) break;
      for (long at = 0; at < n;) {
        const Entry* e = reinterpret_cast<const Entry*>(buffer + at);
        at += e->reclen;
        const char* name = e->name;
        if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
        if (::unlinkat(folder, name, 0) == 0) {
          removed = true;
          continue;
        }
        if (errno != EISDIR && errno != EPERM) continue;
        if (depth < 16) {
          const int sub = ::openat(folder, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
          if (sub >= 0) {
            remove_contents(sub, depth + 1);
            ::close(sub);
          }
        }
        if (::unlinkat(folder, name, AT_REMOVEDIR) == 0) removed = true;
      }
    }
    if (!removed) return;
  }
}

extern "C" void end_peers_and_scratch(int sig) {
  const int saved = errno;
  bool waiting = false;
  for (auto& p : g_peers) {
    const pid_t pid = p.load();
    if (pid > 0 && ::kill(pid, SIGTERM) == 0) waiting = true;
  }
  // Each peer ends on SIGTERM (a workspan command removes its staged outputs first): wait for
  // them, so that none writes into a scratch folder after it is removed; SIGKILL after the grace.
  for (int tick = 0; waiting && tick < kPeerGraceSeconds * 100; ++tick) {
    waiting = false;
    for (auto& p : g_peers) {
      const pid_t pid = p.load();
      if (pid <= 0) continue;
      int status = 0;
      const pid_t done = ::waitpid(pid, &status, WNOHANG);
      if (done == pid || (done < 0 && errno == ECHILD)) {
        p.store(0);
      } else {
        waiting = true;
      }
    }
    if (waiting) sleep_ms(10);
  }
  for (auto& p : g_peers) {
    const pid_t pid = p.load();
    if (pid <= 0) continue;
    ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  for (int i = 0; i < kSlots; ++i)
    if (g_scratch_used[i].load() == 1) remove_tree_in_handler(g_scratch[i]);
  for (int i = std::min(g_made_count.load(), kMadeSlots); i-- > 0;) ::rmdir(g_made[i]);
  errno = saved;
  // The handler this one replaced (workspan's, which removes the staged outputs and dies by the
  // signal), else the default action.
  const struct sigaction& before = g_previous[sig];
  if ((before.sa_flags & SA_SIGINFO) == 0 && before.sa_handler != SIG_DFL &&
      before.sa_handler != SIG_IGN && before.sa_handler != end_peers_and_scratch) {
    before.sa_handler(sig);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Install the handler where another replaced it since (a workspan output staged installs its
// own), keeping the one it replaces to pass the signal on; an ignored signal stays ignored.
void install() {
  const std::lock_guard<std::mutex> lock(g_install);
  for (const int sig : kSignals) {
    struct sigaction now {};
    if (::sigaction(sig, nullptr, &now) != 0) continue;
    if ((now.sa_flags & SA_SIGINFO) == 0 &&
        (now.sa_handler == SIG_IGN || now.sa_handler == end_peers_and_scratch))
      continue;
    g_previous[sig] = now;
    struct sigaction sa {};
    sa.sa_handler = end_peers_and_scratch;
    sigemptyset(&sa.sa_mask);
    for (const int other : kSignals) sigaddset(&sa.sa_mask, other);  // one cleanup at a time
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace

bool remove_tree_in_handler(const char* path) {
  if (::unlink(path) == 0) return true;
  const int folder = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (folder < 0) return errno == ENOENT;
  remove_contents(folder, 0);
  ::close(folder);
  return ::rmdir(path) == 0 || errno == ENOENT;
}

void make_out_folder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> missing;  // innermost first
  for (fs::path p = fs::absolute(dir); !p.empty() && !fs::exists(p); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  install();
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    const std::string text = it->string();
    const int slot = g_made_count.load();
    if (slot < kMadeSlots && text.size() < kPathBytes) {
      std::memcpy(g_made[slot], text.c_str(), text.size() + 1);
      g_made_count.store(slot + 1);  // noted before it is made: the handler's rmdir of a
    }                                // folder not made yet does nothing
    fs::create_directory(*it);
  }
  fs::create_directories(dir);  // what is still missing (a level made meanwhile), or nothing
}

int note_peer(pid_t pid) {
  install();
  for (int i = 0; i < kSlots; ++i) {
    pid_t expected = 0;
    if (g_peers[i].compare_exchange_strong(expected, pid)) return i;
  }
  return -1;
}

void forget_peer(int slot) {
  if (slot >= 0) g_peers[slot].store(0);
}

int note_scratch(const std::filesystem::path& path) {
  const std::string text = std::filesystem::absolute(path).string();
  if (text.size() >= kPathBytes) return -1;
  install();
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_scratch_used[i].compare_exchange_strong(expected, 2)) {
      std::memcpy(g_scratch[i], text.c_str(), text.size() + 1);
      g_scratch_used[i].store(1);
      return i;
    }
  }
  return -1;
}

void forget_scratch(int slot) {
  if (slot >= 0) g_scratch_used[slot].store(0);
}

}  // namespace workspan::bench

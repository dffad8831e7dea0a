// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/output.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <mutex>
#include <optional>
#include <system_error>

#include "common/error.h"
#include "common/input.h"

namespace workspan {

namespace fs = std::filesystem;

namespace {

// The staged temporaries of the live transactions, for the handler of SIGINT, SIGTERM, SIGHUP
// and the other terminating signals (install_handlers) to remove before the process dies (SIGKILL
// cannot be caught: its temporaries stay hidden, named .NAME.partial-PID-N). Fixed storage and
// atomics only: a handler may touch nothing else.
constexpr int kSlots = 256;
constexpr std::size_t kPathBytes = 4096;
char g_staged[kSlots][kPathBytes];
// For a temporary whose absolute path does not fit kPathBytes (a working folder deeper than
// PATH_MAX): its folder, open, and g_staged holds its file name (unlinkat); else -1.
int g_staged_folder[kSlots];
std::atomic<int> g_slot_used[kSlots];

// The folders the command created (note_created_folder), in the order created: removed when
// empty, last first.
constexpr int kFolderSlots = 64;
char g_folders[kFolderSlots][kPathBytes];
std::atomic<int> g_folder_count{0};

void remove_empty_folders() {  // async-signal-safe: rmdir fails on a folder that is not empty
  for (int i = std::min(g_folder_count.load(), kFolderSlots); i-- > 0;) ::rmdir(g_folders[i]);
}

extern "C" void remove_staged_and_die(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_slot_used[i].load() != 1) continue;
    if (g_staged_folder[i] >= 0) {
      ::unlinkat(g_staged_folder[i], g_staged[i], 0);
    } else {
      ::unlink(g_staged[i]);
    }
  }
  remove_empty_folders();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_handler(int sig) {
  struct sigaction sa {};
  sa.sa_handler = remove_staged_and_die;
  sigemptyset(&sa.sa_mask);
  ::sigaction(sig, &sa, nullptr);
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
      install_handler(sig);
    }
    // The other signals whose default action ends the process (Ctrl-\, ulimit -t and -f,
    // timers, kill -USR1): taken only where nobody else handles or ignores them (a profiler's
    // SIGPROF stays its own). The command line ignores SIGXFSZ, so that a write past ulimit -f
    // fails with EFBIG and is reported.
    for (const int sig :
         {SIGQUIT, SIGALRM, SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_DFL &&
          (old.sa_flags & SA_SIGINFO) == 0)
        install_handler(sig);
    }
  });
}

/// Register `path` for removal on a signal; -1 when no slot is free (it then stays behind
/// if the process is interrupted, hidden and named as temporary).
int register_staged(const fs::path& path) {
  install_handlers();
  std::string text = fs::absolute(path).string();
  int folder = -1;
  if (text.size() >= kPathBytes) {
    // Deeper than PATH_MAX (a SIGTERM left the temporary behind there): its folder by a
    // descriptor, opened through the path as given, and its name.
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    text = path.filename().string();
    folder = ::open(parent.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC);
    if (folder < 0 || text.size() >= kPathBytes) {
      if (folder >= 0) ::close(folder);
      return -1;
    }
  }
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slot_used[i].compare_exchange_strong(expected, 2)) {  // 2: being written
      std::memcpy(g_staged[i], text.c_str(), text.size() + 1);
      g_staged_folder[i] = folder;
      g_slot_used[i].store(1);
      return i;
    }
  }
  if (folder >= 0) ::close(folder);
  return -1;
}

void unregister_staged(int slot) {
  if (slot < 0) return;
  const int folder = g_staged_folder[slot];
  g_slot_used[slot].store(0);  // the handler no longer looks at the slot
  if (folder >= 0) ::close(folder);
}

/// Whether process `pid` has exited and waits only to be reaped (state Z in /proc/PID/stat):
/// a run killed a moment ago is such a zombie until its parent reaps it.
bool is_zombie(long long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return false;
  const std::size_t paren = line.rfind(')');  // the name in parentheses may hold blanks
  return paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'Z';
}

/// Remove the temporaries that an earlier run killed by SIGKILL left for `final_path`
/// (.NAME.partial-PID-N.EXT whose process no longer exists).
void remove_stale_temporaries(const fs::path& parent, const std::string& stem) {
  const std::string prefix = "." + stem + ".partial-";
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    long long pid = 0;
    const char* first = name.data() + prefix.size();
    const auto [ptr, err] = std::from_chars(first, name.data() + name.size(), pid);
    if (err != std::errc() || ptr == first || *ptr != '-' || pid <= 0 || pid > INT32_MAX) continue;
    if ((::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) || is_zombie(pid)) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

/// The file `path` names, through symlinks and "./" or "a/../" spellings, for comparing
/// outputs by identity rather than by spelling.
fs::path identity(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  // Follow a symlink at the end by hand: weakly_canonical stops at a dangling one, and the
  // file it points to is the one written.
  for (int hop = 0; hop < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hop) {
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) break;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  const fs::path canonical = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : canonical;
}

/// Throw InputError when `final_path` is a file the command read as an input (common/input.h).
void refuse_input(const fs::path& final_path, const fs::path& requested) {
  if (const std::optional<std::string> input = tracked_input(final_path)) {
    throw InputError("output '" + requested.string() + "' is the input '" + *input +
                     "' of this command; write the output to another file");
  }
}

/// Flush a written file to the disk, so that a full disk or a failing device shows here
/// rather than after the rename (or never).
bool sync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

}  // namespace

OutputTransaction::~OutputTransaction() {
  for (const Entry& e : entries_) {
    if (!committed_) {
      std::error_code ignored;
      fs::remove(e.temporary, ignored);
    }
    unregister_staged(e.slot);
  }
}

bool OutputTransaction::stages(const fs::path& path) const {
  const fs::path id = identity(path);
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const Entry& e) { return identity(e.final_path) == id; });
}

fs::path OutputTransaction::stage(const fs::path& requested) {
  static std::atomic<unsigned> counter{0};
  if (requested.empty()) throw InputError("empty output path; name the file to write");
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(requested, ec))) {
    std::error_code loop;
    (void)fs::status(requested, loop);
    if (loop == std::errc::too_many_symbolic_link_levels) {  // writing replaced the link
      throw InputError("cannot write '" + requested.string() +
                       "': it is a loop of symbolic links; remove them or name another file");
    }
  }
  // A symlink at the destination stays: its target is the file written.
  const fs::path final_path =
      fs::is_symlink(fs::symlink_status(requested, ec)) ? identity(requested) : requested;
  const fs::path parent = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
  if (const fs::file_status ps = fs::status(parent, ec); !fs::is_directory(ps)) {
    // What stands in the way: something else where the folder should be (a file), or the
    // system's reason (a loop of links, a folder that may not be entered); else nothing.
    const std::string why =
        fs::exists(ps) ? "' is not a folder (a file or a device is there); name a folder"
        : ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory
            ? "' cannot be reached (" + ec.message() + "); check the path"
            : "' does not exist; create it first";
    throw InputError("cannot write '" + requested.string() + "': folder '" + parent.string() + why);
  }
  const fs::file_status st = fs::status(final_path, ec);
  if (fs::is_directory(st)) {
    throw InputError("cannot write '" + requested.string() +
                     "': it is a folder; name a file instead");
  }
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    throw InputError("cannot write '" + requested.string() +
                     "': it is a device, FIFO or socket, not a file; name a regular file");
  }
  refuse_input(final_path, requested);
  if (const std::size_t name = final_path.filename().string().size(); name > 255) {
    throw InputError("cannot write '" + requested.string() + "': its name has " +
                     std::to_string(name) +
                     " bytes, more than the 255 a file name may have; shorten it");
  }
  const fs::path id = identity(final_path);
  for (const Entry& e : entries_) {
    if (identity(e.final_path) == id) {
      throw InputError("output '" + requested.string() + "' names the same file as '" +
                       e.requested.string() + "'; give each output its own file");
    }
  }
  // Hidden, named as temporary, and within the 255 bytes a file name may have. Its extension
  // is that of the name the caller gave, which the writers choose the format by: a symlink
  // "link.csv" to "data" (or to "data.ply") gets CSV, as a reader of "link.csv" expects.
  const std::string tail = ".partial-" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter++) + requested.extension().string();
  std::string stem = final_path.stem().string();
  const std::size_t room = 255 - 1 - tail.size();
  if (stem.size() > room) stem.resize(room);
  remove_stale_temporaries(parent, stem);
  const fs::path temporary = parent / ("." + stem + tail);
  entries_.push_back({temporary, final_path, requested, register_staged(temporary)});
  return entries_.back().temporary;
}

void note_created_folder(const fs::path& folder) {
  install_handlers();
  const std::string text = fs::absolute(folder).lexically_normal().string();
  if (text.size() >= kPathBytes) return;
  const int i = g_folder_count.load();
  if (i >= kFolderSlots) return;
  std::memcpy(g_folders[i], text.c_str(), text.size() + 1);
  g_folder_count.store(i + 1);
}

void remove_created_folders() {
  remove_empty_folders();
  g_folder_count.store(0);
}

std::string create_folders(const fs::path& dir, std::vector<fs::path>& created) {
  std::error_code ec;
  // The missing levels, innermost first ("out/" names the folder "out").
  fs::path p = dir.lexically_normal();
  if (!p.has_filename()) p = p.parent_path();
  std::vector<fs::path> missing;
  for (; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    // A link that leads nowhere is not missing: making the folder fails on it with "File
    // exists", which says nothing of the link.
    if (fs::is_symlink(fs::symlink_status(*it, ec))) {
      std::error_code loop;
      (void)fs::status(*it, loop);
      if (loop == std::errc::too_many_symbolic_link_levels) {
        return "'" + it->string() +
               "': it is a loop of symbolic links; remove them or name another folder";
      }
      return "'" + it->string() + "': it is a symbolic link to '" +
             fs::read_symlink(*it, ec).string() +
             "', which does not exist (a dangling link); remove the link or name another folder";
    }
    // Noted before it is made, so that a signal between the two cannot leave it behind (the
    // handler's rmdir of a folder that is not there does nothing); forgotten again if it
    // was there already.
    const int noted = g_folder_count.load();
    note_created_folder(*it);
    const bool made = fs::create_directory(*it, ec);
    if (!made && g_folder_count.load() > noted) g_folder_count.store(noted);
    if (ec || !fs::is_directory(*it)) {
      return "'" + it->string() +
             "': " + (ec ? ec.message() : "a file of that name is in the way") +
             "; name a folder you can write to";
    }
    if (made) created.push_back(*it);
  }
  return "";
}

void OutputTransaction::commit() {
  for (const Entry& e : entries_) {
    std::error_code ec;
    refuse_input(e.final_path, e.requested);  // an input read after the output was staged
    if (!fs::exists(e.temporary, ec)) {
      throw InputError("output '" + e.requested.string() + "' was not written");
    }
    if (!sync_file(e.temporary)) {
      throw InputError("cannot write '" + e.requested.string() +
                       "': the data did not reach the disk; check the free space");
    }
  }
  for (const Entry& e : entries_) {
    std::error_code ec;
    fs::rename(e.temporary, e.final_path, ec);
    if (!ec) unregister_staged(e.slot);  // renamed: a signal must not remove the result
    if (ec) {
      throw InputError("cannot write '" + e.requested.string() + "': " + ec.message());
    }
  }
  committed_ = true;
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& writer) {
  OutputTransaction out;
  writer(out.stage(path));
  out.commit();
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.flush();
  if (!f) {
    throw InputError("cannot write '" + path.string() +
                     "'; check that its folder exists and the disk has room");
  }
}

ChunkedWriter::ChunkedWriter(const std::filesystem::path& path)
    : path_(path), out_(path, std::ios::binary) {
  if (!out_)
    throw InputError("cannot write '" + path.string() + "'; check the folder's permissions");
}

void ChunkedWriter::flush() {
  out_ << text;
  text.clear();
}

void ChunkedWriter::finish() {
  flush();
  out_.flush();
  if (!out_) {
    // The reason: a full disk (ENOSPC) or a file past the size limit, ulimit -f (EFBIG).
    const int error = errno;
    throw InputError("cannot write '" + path_.string() + "' (" +
                     std::strerror(error != 0 ? error : EIO) +
                     "); check the free space of the disk and the file size limit (ulimit -f)");
  }
}

}  // namespace workspan

// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/input.h"

#include <sys/stat.h>

#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include "common/error.h"

namespace workspan {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> tracking{false};
std::mutex tracked_mutex;
std::map<std::pair<dev_t, ino_t>, std::string>& tracked() {
  static std::map<std::pair<dev_t, ino_t>, std::string> inputs;  // identity -> name read under
  return inputs;
}

std::optional<std::pair<dev_t, ino_t>> file_identity(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return std::make_pair(st.st_dev, st.st_ino);
}

}  // namespace

void track_inputs(bool on) {
  tracking.store(on);
}

std::optional<std::string> tracked_input(const fs::path& path) {
  if (!tracking.load()) return std::nullopt;
  const auto id = file_identity(path);
  if (!id) return std::nullopt;
  const std::lock_guard<std::mutex> lock(tracked_mutex);
  const auto it = tracked().find(*id);
  if (it == tracked().end()) return std::nullopt;
  return it->second;
}

void check_input_file(const fs::path& path, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory) {
    // A folder on the way that may not be entered, a loop of links, a name too long: the
    // system's reason, not "does not exist".
    throw InputError("cannot open " + what + " '" + path.string() + "': " + ec.message() +
                     "; check the path and its folders' permissions");
  }
  if (ec || !fs::exists(st)) {
    throw InputError("cannot open " + what + " '" + path.string() +
                     "': it does not exist; check the path");
  }
  if (fs::is_directory(st)) {
    throw InputError("cannot read " + what + " '" + path.string() +
                     "': it is a folder; name a file");
  }
  if (!fs::is_regular_file(st)) {
    throw InputError("cannot read " + what + " '" + path.string() +
                     "': it is not a regular file (a device, FIFO or socket has no end); "
                     "copy the data into a file first");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) {
    throw InputError("cannot read " + what + " '" + path.string() + "': " + ec.message());
  }
  if (size > kMaxInputBytes) {
    throw InputError(what + " '" + path.string() + "' has " + std::to_string(size) +
                     " bytes, more than the limit of " + std::to_string(kMaxInputBytes) +
                     " (1 GiB); down-sample or split it");
  }
  if (tracking.load()) {
    if (const auto id = file_identity(path)) {
      const std::lock_guard<std::mutex> lock(tracked_mutex);
      tracked().emplace(*id, path.string());
    }
  }
}

std::string read_input_file(const fs::path& path, const std::string& what) {
  check_input_file(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError("cannot open " + what + " '" + path.string() +
                     "'; check that the file is readable");
  }
  std::string text;
  // The size checked above, reserved once: no regrowth (and copy) of a large file's text.
  std::error_code size_error;
  const std::uintmax_t size = fs::file_size(path, size_error);
  if (!size_error && size <= kMaxInputBytes) text.reserve(static_cast<std::size_t>(size));
  // On the heap: 64 KiB on the stack was the whole of a 64 KiB stack (ulimit -s 64: SIGSEGV).
  std::vector<char> buffer(std::size_t{1} << 16);
  while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0) {
    text.append(buffer.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxInputBytes) {  // the file grew while it was read
      throw InputError(what + " '" + path.string() + "' grew past the limit of " +
                       std::to_string(kMaxInputBytes) + " bytes while it was read");
    }
  }
  if (in.bad()) throw InputError("cannot read " + what + " '" + path.string() + "': read error");
  return text;
}

}  // namespace workspan

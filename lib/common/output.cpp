// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/output.h"

#include <unistd.h>
#include <atomic>
#include <fstream>
#include <system_error>

#include "common/error.h"

namespace workspan {

namespace fs = std::filesystem;

OutputTransaction::~OutputTransaction() {
  if (committed_) return;
  for (const Entry& e : entries_) {
    std::error_code ignored;
    fs::remove(e.temporary, ignored);
  }
}

fs::path OutputTransaction::stage(const fs::path& final_path) {
  static std::atomic<unsigned> counter{0};
  if (final_path.empty()) throw InputError("empty output path; name the file to write");
  const fs::path parent = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    throw InputError("cannot write '" + final_path.string() + "': folder '" + parent.string() +
                     "' does not exist; create it first");
  }
  if (fs::is_directory(final_path, ec)) {
    throw InputError("cannot write '" + final_path.string() +
                     "': it is a folder; name a file instead");
  }
  for (const Entry& e : entries_) {
    if (e.final_path == final_path) {
      throw InputError("output '" + final_path.string() +
                       "' is named twice; give each output its own file");
    }
  }
  const std::string name = "." + final_path.stem().string() + ".partial-" +
                           std::to_string(::getpid()) + "-" + std::to_string(counter++) +
                           final_path.extension().string();
  entries_.push_back({parent / name, final_path});
  return entries_.back().temporary;
}

void OutputTransaction::commit() {
  for (const Entry& e : entries_) {
    std::error_code ec;
    if (!fs::exists(e.temporary, ec)) {
      throw InputError("output '" + e.final_path.string() + "' was not written");
    }
  }
  for (const Entry& e : entries_) {
    std::error_code ec;
    fs::rename(e.temporary, e.final_path, ec);
    if (ec) {
      throw InputError("cannot write '" + e.final_path.string() + "': " + ec.message());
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

}  // namespace workspan

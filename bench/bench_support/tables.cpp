// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/tables.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

#include "bench_support/interrupt.h"

namespace workspan::bench {

std::string write_tables(const std::filesystem::path& dir, const std::string& name,
                         const std::string& csv, const std::string& md) {
  namespace fs = std::filesystem;
  struct Table {
    fs::path path, temporary;
    const std::string& text;
  };
  const std::string hidden = "." + name + ".partial-" + std::to_string(::getpid()) + "-0";
  Table tables[] = {{dir / (name + ".csv"), dir / (hidden + ".csv"), csv},
                    {dir / (name + ".md"), dir / (hidden + ".md"), md}};
  // Removed by a signal too (interrupt.h), and forgotten once renamed or removed.
  int slots[] = {note_scratch(tables[0].temporary), note_scratch(tables[1].temporary)};
  struct Forget {
    int* slots;
    ~Forget() {
      for (int k = 0; k < 2; ++k) forget_scratch(slots[k]);
    }
  } forget{slots};
  const auto remove_temporaries = [&] {
    for (const Table& t : tables) {
      std::error_code ignored;
      fs::remove(t.temporary, ignored);
    }
  };
  for (const Table& t : tables) {
    errno = 0;
    std::ofstream out(t.temporary, std::ios::binary);
    out.write(t.text.data(), static_cast<std::streamsize>(t.text.size()));
    out.close();  // the last of the text reaches the file here: check after it
    if (!out) {
      const int error = errno != 0 ? errno : EIO;
      remove_temporaries();
      return "cannot write " + t.path.string() + " (" + std::strerror(error) +
             "); check the free space of the disk and the file size limit (ulimit -f)";
    }
  }
  for (const Table& t : tables) {
    std::error_code ec;
    fs::rename(t.temporary, t.path, ec);
    if (ec) {
      remove_temporaries();
      return "cannot rename a table onto " + t.path.string() + " (" + ec.message() + ")";
    }
  }
  return "";
}

RemovedWhenDone::RemovedWhenDone(std::filesystem::path folder)
    : path(std::move(folder)), slot_(note_scratch(path)) {}

RemovedWhenDone::~RemovedWhenDone() {
  std::error_code ignored;
  std::filesystem::remove_all(path, ignored);
  forget_scratch(slot_);
}

}  // namespace workspan::bench

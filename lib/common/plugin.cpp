// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/plugin.h"

#include <dlfcn.h>

#include <filesystem>
#include <vector>

namespace workspan {

void* find_plugin_symbol(const char* name, const char* built_path, const char* symbol,
                         const void* anchor, std::string& errors) {
  std::vector<std::string> candidates;
  Dl_info self{};
  if (::dladdr(anchor, &self) != 0 && self.dli_fname) {
    candidates.push_back((std::filesystem::path(self.dli_fname).parent_path() / name).string());
  }
  candidates.emplace_back(built_path);
  errors.clear();
  for (const std::string& c : candidates) {
    if (void* handle = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      if (void* f = ::dlsym(handle, symbol)) return f;
    }
    const char* e = ::dlerror();
    errors += std::string(errors.empty() ? "" : "; ") + (e ? e : c);
  }
  return nullptr;
}

}  // namespace workspan

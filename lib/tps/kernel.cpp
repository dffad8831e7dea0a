// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/kernel.h"

#include <cstring>
#include <initializer_list>

namespace workspan {

const char* kernel_name(Kernel kernel) {
  switch (kernel) {
    case Kernel::Paper:
      return "paper";
    case Kernel::Biharmonic:
      return "biharmonic";
    case Kernel::Wendland:
      return "wendland";
  }
  return "unknown";
}

bool parse_kernel(const char* name, Kernel& out) {
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic, Kernel::Wendland}) {
    if (std::strcmp(name, kernel_name(k)) == 0) {
      out = k;
      return true;
    }
  }
  return false;
}

}  // namespace workspan

// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/version.h"

namespace workspan {

std::string version() {
  return WORKSPAN_VERSION;
}

}  // namespace workspan

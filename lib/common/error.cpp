// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/error.h"

namespace workspan {
namespace {

// A mark is kOpen name kClose: two control characters that no message text holds (file text
// quoted in a message is printed through cli/'s escaping, which writes them as \x01, \x02).
constexpr char kOpen = '\x01', kClose = '\x02';

bool is_name(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.')) return false;
  return true;
}

}  // namespace

std::string param(std::string_view name) {
  std::string out;
  out.reserve(name.size() + 2);
  out += kOpen;
  out += name;
  out += kClose;
  return out;
}

std::string render_message(std::string_view raw,
                           const std::function<std::string(std::string_view)>& rename) {
  std::string out;
  out.reserve(raw.size());
  std::size_t at = 0;
  while (at < raw.size()) {
    const std::size_t open = raw.find(kOpen, at);
    if (open == std::string_view::npos) break;
    const std::size_t close = raw.find(kClose, open + 1);
    const std::string_view name = close == std::string_view::npos
                                      ? std::string_view()
                                      : raw.substr(open + 1, close - open - 1);
    out += raw.substr(at, open - at);
    if (is_name(name)) {
      out += rename(name);
      at = close + 1;
    } else {
      out += kOpen;
      at = open + 1;
    }
  }
  out += raw.substr(at);
  return out;
}

std::string plain_message(std::string_view raw) {
  return render_message(raw, [](std::string_view name) { return std::string(name); });
}

std::string raw_message(const std::exception& e) {
  if (const auto* marked = dynamic_cast<const MarkedError*>(&e)) return marked->raw();
  return e.what();
}

}  // namespace workspan

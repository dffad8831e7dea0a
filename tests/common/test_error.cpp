// SPDX-License-Identifier: GPL-3.0-or-later
// Parameter marks in error messages (common/error.h): the library's what() names the
// parameter, a caller that knows its own names (the command line's flags) renders them.
#include <catch2/catch.hpp>

#include "common/error.h"

using namespace workspan;

TEST_CASE("error: what() names the parameter, raw() keeps the mark for a renderer", "[error]") {
  const InputError e(param("landmarks.count") + " 3 is too small; use " + param("landmarks.count") +
                     " >= 5");
  CHECK(std::string(e.what()) == "landmarks.count 3 is too small; use landmarks.count >= 5");
  CHECK(e.raw() != e.what());
  const std::string flags = render_message(e.raw(), [](std::string_view name) {
    return name == "landmarks.count" ? std::string("--count") : std::string(name);
  });
  CHECK(flags == "--count 3 is too small; use --count >= 5");
  // A wrapper that throws again keeps the marks through raw_message.
  const ComputeError wrapped("stage: " + raw_message(e));
  CHECK(std::string(wrapped.what()) ==
        "stage: landmarks.count 3 is too small; use landmarks.count >= 5");
  CHECK(raw_message(std::runtime_error("plain")) == "plain");
}

TEST_CASE("error: text that only looks like a mark is left as it is", "[error]") {
  for (const std::string& text :
       {std::string("\x01") + "unclosed", std::string("\x01") + "Upper.Case\x02",
        std::string("\x01\x02"), std::string("no marks at all")}) {
    INFO(text);
    CHECK(plain_message(text) == text);
  }
  CHECK(plain_message("a " + param("spline.lambda") + "\x01") == "a spline.lambda\x01");
}

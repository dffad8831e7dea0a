// SPDX-License-Identifier: GPL-3.0-or-later
// workspan's command line. Exit status (docs/command-line.md): 0 done; 2 bad usage, with a
// usage line; 1 bad input or a failed computation, with one line `workspan: error: ...`.
#include <exception>
#include <functional>
#include <iostream>
#include <new>
#include <regex>
#include <string_view>
#include <vector>

#include "cli/command.h"
#include "common/error.h"
#include "common/threads.h"
#include "common/version.h"
#include "tps/simd.h"
#include "tps/spline.h"

namespace {

/// The message with control characters from the input (a NUL, an escape sequence, a line
/// break) shown as \xNN, so that the error stays one plain line.
std::string printable(const std::string& what) {
  std::string out;
  for (const char ch : what) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

/// The message with each hidden temporary of an OutputTransaction (DIR/.NAME.partial-PID-N.EXT,
/// named by a writer that failed on it) shown as the output it stands for (DIR/NAME.EXT).
std::string without_temporaries(const std::string& what) {
  static const std::regex temporary(R"((^|[/'" ])(\./)?\.([^/'"]+?)\.partial-[0-9]+-[0-9]+)");
  return std::regex_replace(what, temporary, "$1$3");
}

/// The name of the flag that sets parameter `name` ("scope.field", common/error.h) in the
/// command `leaf` (a subcommand of `top`, or `top` itself), or "" when it has none. A command
/// owns the scopes of the options it sets; a few flags are named otherwise than their field.
std::string own_flag(const CLI::App& top, const CLI::App& leaf, std::string_view name) {
  struct Rename {
    const char *command, *param, *flag;
  };
  static constexpr Rename kRenames[] = {
      {"boundary", "boundary.wrap_alpha", "--alpha"},
      {"boundary", "boundary.wrap_offset", "--offset"},
      {"map", "boundary.method", "--boundary"},
  };
  for (const Rename& r : kRenames)
    if (top.get_name() == r.command && name == r.param) return r.flag;
  struct Scopes {
    const char* command;
    std::vector<std::string_view> scopes;
  };
  static const Scopes kScopes[] = {
      {"boundary", {"boundary"}}, {"landmarks", {"landmarks"}},
      {"tps", {"spline"}},        {"simulate", {"simulate"}},
      {"filter", {"filter"}},     {"map", {"map", "landmarks", "spline", "filter"}},
  };
  const std::size_t dot = name.find('.');
  if (dot == std::string_view::npos) return "";
  const std::string_view scope = name.substr(0, dot);
  std::string flag = "--" + std::string(name.substr(dot + 1));
  for (char& c : flag)
    if (c == '_') c = '-';
  for (const Scopes& s : kScopes) {
    if (top.get_name() != s.command) continue;
    for (const std::string_view owned : s.scopes)
      if (owned == scope && leaf.get_option_no_throw(flag) != nullptr) return flag;
  }
  return "";
}

/// A library error as the command line says it: each parameter mark (common/error.h) as the
/// flag of the command that ran, else as the flag of the command that sets it ("workspan
/// boundary --method"), else as the parameter's name.
std::string cli_message(const CLI::App& app, const std::string& raw) {
  const std::vector<CLI::App*> ran = app.get_subcommands();
  if (ran.empty()) return workspan::plain_message(raw);
  const CLI::App& top = *ran.front();
  const CLI::App* leaf = &top;
  while (!leaf->get_subcommands().empty()) leaf = leaf->get_subcommands().front();
  return workspan::render_message(raw, [&](std::string_view name) {
    if (std::string flag = own_flag(top, *leaf, name); !flag.empty()) return flag;
    const std::string_view scope = name.substr(0, name.find('.'));
    const std::vector<const CLI::App*> named =
        app.get_subcommands(std::function<bool(const CLI::App*)>(
            [&](const CLI::App* a) { return a->get_name() == scope; }));
    const CLI::App* other = named.empty() ? nullptr : named.front();
    if (other != nullptr && other != &top) {
      if (std::string flag = own_flag(*other, *other, name); !flag.empty())
        return "workspan " + std::string(scope) + " " + flag;
    }
    return std::string(name);
  });
}

int usage_error(const std::string& what) {
  std::cerr << "workspan: usage: " << printable(what) << "\n"
            << "Run 'workspan --help' for the commands, 'workspan COMMAND --help' for one.\n";
  return 2;
}

int input_error(const std::string& what) {
  std::cerr << "workspan: error: " << printable(without_temporaries(what)) << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    workspan::simd::select_target_from_environment();  // WORKSPAN_SIMD
    workspan::thread_count();                          // checks WORKSPAN_THREADS
  } catch (const workspan::InputError& e) {
    return input_error(e.what());
  }
  CLI::App app{"workspan " + workspan::version() +
               ": map a patient's recorded range of motion onto a robot's object workspace\n"
               "with a thin plate spline fitted to boundary landmarks."};
  app.name("workspan");
  app.set_version_flag("--version", std::function<std::string()>([] {
                         return "workspan " + workspan::version() +
                                "\nsimd: " + workspan::simd::describe() +
                                "\nlapack: " + workspan::lapack_description();
                       }));
  // Before the command, so that it holds for the whole run (the version line shows it too).
  app.add_option_function<int>(
         "--threads", [](int n) { workspan::set_thread_count(n); },
         "threads of OpenBLAS and of the batch loops, given before the command (default: "
         "WORKSPAN_THREADS, else every hardware thread; 1 for a real-time caller)")
      ->check(CLI::Range(1, 1024))
      ->trigger_on_parse();
  app.require_subcommand(1);
  app.fallthrough(false);
  for (const workspan::cli::CommandSetup setup : workspan::cli::registered_commands()) setup(app);

  try {
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  } catch (const workspan::InputError& e) {
    return input_error(cli_message(app, e.raw()));
  } catch (const workspan::ComputeError& e) {
    return input_error(cli_message(app, e.raw()));
  } catch (const std::bad_alloc&) {
    return input_error(
        "out of memory; use a smaller input (down-sample it with 'workspan filter')");
  } catch (const std::exception& e) {
    return input_error(std::string("internal error: ") + e.what() +
                       "; please report it with the command line");
  } catch (...) {
    return input_error("internal error of unknown kind; please report it with the command line");
  }
}

// SPDX-License-Identifier: GPL-3.0-or-later
// workspan's command line. Exit status (docs/command-line.md): 0 done; 2 bad usage, with a
// usage line; 1 bad input or a failed computation, with one line `workspan: error: ...`.
#include <cctype>
#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <new>
#include <regex>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "cli/command.h"
#include "common/error.h"
#include "common/input.h"
#include "common/memory.h"
#include "common/output.h"
#include "common/threads.h"
#include "common/version.h"
#include "tps/simd.h"
#include "tps/spline.h"

namespace {

/// The length of the well-formed UTF-8 sequence at s[i] (2 to 4 bytes, no overlong form, no
/// surrogate, at most U+10FFFF), or 0.
std::size_t utf8_sequence(const std::string& s, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = at(i);
  const std::size_t n = c >= 0xc2 && c <= 0xdf   ? 2
                        : c >= 0xe0 && c <= 0xef ? 3
                        : c >= 0xf0 && c <= 0xf4 ? 4
                                                 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((at(i + k) & 0xc0) != 0x80) return 0;
  const unsigned char d = at(i + 1);
  if ((c == 0xe0 && d < 0xa0) || (c == 0xed && d > 0x9f) || (c == 0xf0 && d < 0x90) ||
      (c == 0xf4 && d > 0x8f))
    return 0;
  return n;
}

/// The message with control characters from the input shown as \xNN, so that the error stays
/// one plain line that no terminal interprets: C0 (a NUL, an escape, a line break), DEL, the
/// C1 controls U+0080-U+009F (in UTF-8; U+009B starts a terminal sequence like ESC [), and
/// every byte that is not part of well-formed UTF-8 (a raw 0x9b among them).
std::string printable(const std::string& what) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  const auto escape = [&](unsigned char c) {
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
  };
  for (std::size_t i = 0; i < what.size();) {
    const auto c = static_cast<unsigned char>(what[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) {
        escape(c);
      } else {
        out += what[i];
      }
      ++i;
      continue;
    }
    const std::size_t n = utf8_sequence(what, i);
    if (n == 0) {
      escape(c);
      ++i;
    } else if (n == 2 && c == 0xc2 && static_cast<unsigned char>(what[i + 1]) <= 0x9f) {
      escape(c);  // a C1 control: both bytes shown
      escape(static_cast<unsigned char>(what[i + 1]));
      i += 2;
    } else {
      out.append(what, i, n);
      i += n;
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
      {"filter", {"filter"}},     {"map", {"map", "landmarks", "spline", "filter", "hulls"}},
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
  std::cerr << "workspan: usage: " << printable(what)
            << " (workspan --help lists the commands, workspan COMMAND --help the flags of one)\n";
  return 2;
}

int input_error(const std::string& what) {
  workspan::remove_created_folders();  // the empty folders a failed command made (--export)
  std::cerr << "workspan: error: " << printable(without_temporaries(what)) << "\n";
  return 1;
}

/// An empty argument (or one of commas only), as a missing value: a usage error (exit 2), as
/// CLI11 makes of `--method=` and of a value that is no number (`--c-theta 0.1abc`; an empty
/// one exited 1). CLI11 reads `--alpha ''` as the flag without its value, so the default would
/// run, and `--sor=` or `--sor=,` as `--sor` alone (its default steps ran). "" when there is
/// none.
std::string empty_argument(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    const std::size_t equals = arg.rfind("--", 0) == 0 ? arg.find('=') : std::string_view::npos;
    const std::string_view value = equals == std::string_view::npos ? arg : arg.substr(equals + 1);
    // Commas alone are empty too: CLI11 splits `--ror ,` into nothing, the flag's defaults.
    if (value.find_first_not_of(',') != std::string_view::npos) continue;
    if (equals != std::string_view::npos) {
      return (value.empty() ? std::string("an empty value")
                            : "a value of commas only ('" + std::string(value) + "')") +
             " in '" + std::string(arg) + "'; give a value, or leave the flag out for its default";
    }
    const std::string what = argv[i][0] == '\0'
                                 ? "an empty argument"
                                 : "an argument of commas only ('" + std::string(argv[i]) + "')";
    return i > 1 ? what + " after '" + std::string(argv[i - 1]) +
                       "'; give a value, or leave the flag out for its default"
                 : what + "; give a command";
  }
  return "";
}

/// The long names (without "--") of the options of `app` and its commands that take
/// comma-separated values (--sor K,STD, --ror RADIUS,MIN, --dimensions W,D,H).
void comma_separated_options(const CLI::App& app, std::set<std::string>& names) {
  for (const CLI::Option* option : app.get_options()) {
    if (option->get_delimiter() != ',') continue;
    for (const std::string& name : option->get_lnames()) names.insert(name);
  }
  for (const CLI::App* command : app.get_subcommands({})) comma_separated_options(*command, names);
}

/// A usage error for an empty field in a comma-separated value (`--ror ,8,1`, `--sor 8,,1`,
/// `--dimensions 0.1,0.2,`): CLI11 drops empty fields, so ',8,1' ran as RADIUS 8, MIN 1 and
/// '0.01,,2' as 0.01,2. "" when there is none. Values of commas only are empty_argument's.
std::string empty_field(const CLI::App& app, int argc, char** argv) {
  std::set<std::string> names;
  comma_separated_options(app, names);
  const auto empty_in = [](std::string_view v) {
    return !v.empty() && (v.front() == ',' || v.back() == ',' || v.find(",,") != v.npos);
  };
  const auto message = [](std::string_view value, std::string_view flag) {
    return "an empty field in '" + std::string(value) + "' of '" + std::string(flag) +
           "'; give a value between every two commas, with none before the first or after the "
           "last";
  };
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg(argv[i]);
    if (arg.rfind("--", 0) != 0) continue;
    const std::size_t equals = arg.find('=');
    const std::string_view flag = arg.substr(0, equals);
    if (names.count(std::string(flag.substr(2))) == 0) continue;
    if (equals != std::string_view::npos) {
      if (empty_in(arg.substr(equals + 1))) return message(arg.substr(equals + 1), flag);
      continue;
    }
    // Its values: the arguments up to the next flag (a negative number is a value).
    for (int k = i + 1; k < argc; ++k) {
      const std::string_view value(argv[k]);
      if (value.size() > 1 && value[0] == '-' && !(std::isdigit(value[1]) || value[1] == '.'))
        break;
      if (empty_in(value)) return message(value, flag);
    }
  }
  return "";
}

/// A usage error for a command name that is not one (CLI11 says only that a command is
/// required), before CLI11 parses; "" when the command words are fine.
std::string early_usage_error(const CLI::App& app, int argc, char** argv) {
  // The command words: skip the options given before the command (--threads N).
  const CLI::App* level = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--threads") {
      ++i;
      continue;
    }
    if (word.rfind('-', 0) == 0) break;  // an option: CLI11 judges the rest
    const std::vector<const CLI::App*> commands = level->get_subcommands({});
    if (commands.empty()) break;  // a command without subcommands: its positionals follow
    const CLI::App* next = nullptr;
    std::string names;
    for (const CLI::App* c : commands) {
      if (c->get_name() == word) next = c;
      names += (names.empty() ? "" : ", ") + c->get_name();
    }
    if (next == nullptr) {
      if (level == &app) return "unknown command '" + word + "'; the commands are " + names;
      return "unknown command '" + level->get_name() + " " + word + "'; the commands of '" +
             level->get_name() + "' are " + names;
    }
    level = next;
  }
  return "";
}

/// Whether the decimal digits of `value` (optional sign) fit a 64-bit whole number.
bool fits_whole_number(const std::string& value, bool is_unsigned) {
  const char* begin = value.data() + (value.front() == '+' ? 1 : 0);
  const char* end = value.data() + value.size();
  if (is_unsigned && value.front() != '-') {
    unsigned long long u = 0;
    return std::from_chars(begin, end, u).ec == std::errc();
  }
  long long v = 0;
  return std::from_chars(begin, end, v).ec == std::errc();
}

/// Numbers on the command line are decimal. CLI11 reads integers with strtoll's base 0, so
/// `--count 010` would be 8 and `0x10` 16, and floats with strtod, which takes hex floats
/// (`0x1p1`); each number option refuses those spellings (a usage error, as `--count abc` is).
/// inf and nan pass, for the flags' own range messages.
void decimal_numbers_only(CLI::App& app) {
  static const std::regex integer("[+-]?(0|[1-9][0-9]*)");
  static const std::regex real(
      "[+-]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(inf|infinity|nan)",
      std::regex::icase);
  for (CLI::Option* option : app.get_options()) {
    const std::string type = option->get_type_name();
    const bool is_unsigned = type.rfind("UINT", 0) == 0;
    const bool is_integer = type.rfind("INT", 0) == 0 || is_unsigned;
    if (!is_integer && type.rfind("FLOAT", 0) != 0) continue;
    option->check(CLI::Validator(
        [is_integer, is_unsigned](std::string& value) -> std::string {
          if (!std::regex_match(value, is_integer ? integer : real)) {
            return value + " is not a " + (is_integer ? "whole" : "decimal") +
                   " number; write it in decimal digits" +
                   (is_integer ? " without leading zeros" : "") + " (no 0x, 0b or 0o prefix)";
          }
          // strtoll, under CLI11, gives its largest value for a number past it, and that would
          // be read as given (--downsample 99999999999999999999 kept 2^63 - 1).
          if (is_integer && !fits_whole_number(value, is_unsigned)) {
            return value + " is beyond the range of a whole number (" +
                   (is_unsigned ? std::string("0 to 18446744073709551615")
                                : std::string("-9223372036854775808 to 9223372036854775807")) +
                   "); give a value the flag's help allows";
          }
          return "";
        },
        ""));
  }
  for (CLI::App* command : app.get_subcommands({})) decimal_numbers_only(*command);
}

/// After a command: what it printed must have reached the standard output (a closed pipe or a
/// full disk there is an error, not a success).
int checked_exit(int status) {
  std::cout.flush();
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
    const int error = errno;
    std::cerr << "workspan: error: cannot write to the standard output ("
              << std::strerror(error != 0 ? error : EIO)
              << "): what the command printed is lost (the files it wrote are complete)\n";
    return status == 0 ? 1 : status;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  // A reader that goes away (`workspan ... | head`) makes writes fail with EPIPE, which the
  // command reports, instead of killing it with SIGPIPE in the middle of an output.
  std::signal(SIGPIPE, SIG_IGN);
  // A write past the file size limit (ulimit -f) fails with EFBIG, which the command reports
  // and after which it removes its temporaries, instead of SIGXFSZ killing it mid-write.
  std::signal(SIGXFSZ, SIG_IGN);
  // OpenBLAS (opened by the dense fit, tps/lapack.h) keeps its idle threads polling with
  // sched_yield for 2^28 cycles, about 0.1 s, after each parallel call before they sleep: through
  // the whole refinement and the residual check of `tps fit`, whose own threads then shared the
  // cores with them. 2^20 cycles (about 0.4 ms) keeps them awake between the factorisation's
  // calls. Read when OpenBLAS is opened; one set by the user stays. (Here, before any thread.)
  (void)::setenv("OPENBLAS_THREAD_TIMEOUT", "20", 0);
  workspan::track_inputs(true);    // no output may be written over an input (common/input.h)
  workspan::use_huge_page_heap();  // arrays of megabytes: fewer page faults (common/memory.h)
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
         "threads of the batch loops and of OpenBLAS (at most the hardware's), given before the "
         "command (default: WORKSPAN_THREADS, else every hardware thread; 1 for a real-time "
         "caller)")
      ->check(CLI::Range(1, workspan::kMaxThreads))
      ->trigger_on_parse();
  app.require_subcommand(1);
  app.fallthrough(false);
  for (const workspan::cli::CommandSetup setup : workspan::cli::registered_commands()) setup(app);
  decimal_numbers_only(app);

  if (const std::string empty = empty_argument(argc, argv); !empty.empty())
    return usage_error(empty);
  if (const std::string early = early_usage_error(app, argc, argv); !early.empty())
    return usage_error(early);
  if (const std::string field = empty_field(app, argc, argv); !field.empty())
    return usage_error(field);
  try {
    app.parse(argc, argv);
    return checked_exit(0);
  } catch (const CLI::CallForHelp& e) {
    return checked_exit(app.exit(e));
  } catch (const CLI::CallForAllHelp& e) {
    return checked_exit(app.exit(e));
  } catch (const CLI::CallForVersion& e) {
    return checked_exit(app.exit(e));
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

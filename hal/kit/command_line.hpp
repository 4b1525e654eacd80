#pragma once
// One command-line layer for every program: a program DECLARES its options,
// each bound to the variable that holds its default, and parse() fills them
// strictly. What it gives every program alike:
//   - the usage text, generated from the declarations (--help or -h prints it
//     on stdout, exit 0);
//   - every error as "PROGRAM: --option: what was wrong (got 'X')" on stderr,
//     exit 2: an unknown option, a missing value, a malformed or out-of-range
//     number, an option given twice that is not repeatable, a missing
//     required option or positional, an unexpected positional;
//   - outputs checked writable (the parent directory exists and is writable,
//     the path is not a directory) while parsing, before any work.
// "--name value" and "--name=value" both work; "--" ends the options. A value
// that starts with "--" is taken for a forgotten value ("--seed --wind"),
// "--name=--x" passes it anyway. Nothing here throws (but std::bad_alloc at
// start-up); it is meant for main() before the work begins, so it allocates.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hal::kit {

// A closed or open interval for a number option; its text names it in
// messages ("a number > 0", "a number in [0, 1]").
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Bounds any() { return {}; }
  static Bounds at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds between(double lo, double hi) { return {lo, hi, false, false}; }
  bool holds(double v) const noexcept;
  std::string text() const;  // "", ">= 0", "> 0", "in [0, 1]"
};

// Why a path cannot be written as a file (empty when it can): it is a
// directory, its parent does not exist or is not a directory that takes a new
// file (a file is made there and removed to prove it), or it exists and is
// not writable.
std::string output_file_problem(std::string_view path);
// Why a path cannot be used as an output directory: it exists and is not a
// writable directory, or it does not exist and its parent is not an existing
// writable directory (a program creates one level, never a chain).
std::string output_dir_problem(std::string_view path);

class CommandLine {
 public:
  // Checks a value: the empty string when it is accepted, else what is wrong.
  using Handler = std::function<std::string(std::string_view value)>;

  // `program`: the name in messages and usage; `about`: what it does, printed
  // under the usage line (may hold several lines).
  explicit CommandLine(std::string program, std::string about = {});

  // --- options; `name` with its dashes ("--seed"); `metavar` names the value
  // in the usage text; `help` may hold several lines. The bound variable's
  // value at declaration is the default, shown in the usage text (see
  // hide_default()).
  CommandLine& flag(std::string_view name, bool& out, std::string_view help);
  // A switch that turns something off: `out` becomes false when given ("--no-camera").
  CommandLine& off_switch(std::string_view name, bool& out, std::string_view help);
  CommandLine& text(std::string_view name, std::string& out, std::string_view metavar, std::string_view help);
  // One of `choices` exactly.
  CommandLine& choice(std::string_view name, std::string& out, std::vector<std::string> choices, std::string_view help);
  // A file the program writes / a directory it writes into (see
  // output_*_problem); a default that is not empty is checked too, at the end
  // of parse().
  CommandLine& output_file(std::string_view name, std::string& out, std::string_view metavar, std::string_view help);
  CommandLine& output_dir(std::string_view name, std::string& out, std::string_view metavar, std::string_view help);
  // A whole number without sign or fraction, in [lo, hi] (and in Int's range;
  // kNoLimit for no upper bound).
  static constexpr std::uint64_t kNoLimit = std::numeric_limits<std::uint64_t>::max();
  template <class Int>
    requires std::is_integral_v<Int>
  CommandLine& count(std::string_view name, Int& out, std::uint64_t lo, std::uint64_t hi, std::string_view metavar,
                     std::string_view help) {
    const auto type_max = static_cast<std::uint64_t>(std::numeric_limits<Int>::max());
    return count_of(name, [&out](std::uint64_t v) { out = static_cast<Int>(v); }, std::to_string(out), lo,
                    std::min(hi, type_max), hi >= type_max, metavar, help);
  }
  // A finite number within `bounds`.
  CommandLine& number(std::string_view name, double& out, Bounds bounds, std::string_view metavar,
                      std::string_view help);
  // The same, set only when given (no default).
  CommandLine& number(std::string_view name, std::optional<double>& out, Bounds bounds, std::string_view metavar,
                      std::string_view help);
  // Exactly out.size() numbers separated by commas ("1,2.5,-3"), each within `bounds`.
  CommandLine& numbers(std::string_view name, std::span<double> out, Bounds bounds, std::string_view metavar,
                       std::string_view help);
  // Between min_n and max_n numbers separated by commas, each within `bounds`.
  CommandLine& numbers(std::string_view name, std::vector<double>& out, std::size_t min_n, std::size_t max_n,
                       Bounds bounds, std::string_view metavar, std::string_view help);
  // A value the program checks itself (a fault spec, an address): `check`
  // stores it and returns what is wrong, or "".
  CommandLine& value(std::string_view name, std::string_view metavar, std::string_view help, Handler check);
  // The same, and the option may be given any number of times, each value in order.
  CommandLine& repeated(std::string_view name, std::string_view metavar, std::string_view help, Handler check);

  // --- modifiers of the option declared last.
  CommandLine& required();      // parse() refuses the command line without it
  CommandLine& hide_default();  // the default means "not given" (an empty path, 0 = "the paper's count")

  // --- positionals, in order; the required ones first.
  CommandLine& positional(std::string_view metavar, std::string& out, std::string_view help, bool required = true);
  CommandLine& positional(std::string_view metavar, std::string_view help, Handler check, bool required = true);
  // Every positional after the declared ones (the arguments of a subcommand).
  CommandLine& rest(std::string_view metavar, std::vector<std::string>& out, std::string_view help);

  // Text after the options in the usage text (exit status, examples).
  CommandLine& epilog(std::string_view text);

  // Parses argv[1..argc). Returns nothing when the program goes on, or the
  // status to exit with: 0 after --help (the usage text on `out`), 2 after an
  // error (one line on `err`).
  std::optional<int> parse(int argc, const char* const* argv, std::FILE* out = stdout, std::FILE* err = stderr);

  // After parse(): whether the option was on the command line.
  bool given(std::string_view name) const;
  // After parse(): every option given, in the command line's order, with its
  // value ("" for a flag): to record how a run was asked for.
  struct Given {
    std::string name, value;
  };
  const std::vector<Given>& given_in_order() const { return given_in_order_; }
  std::string usage() const;
  const std::string& program() const { return program_; }

  // For a check the program makes after parse() (options that contradict
  // each other, a value out of a range known only later): prints
  // "PROGRAM: OPTION: WHAT (got 'GOT')" ("(got ...)" left out without
  // `got`) on `err` and returns 2.
  int fail(std::string_view option, std::string_view what, std::optional<std::string_view> got = std::nullopt,
           std::FILE* err = stderr) const;

 private:
  struct Option {
    std::string name, metavar, help, default_text;
    bool takes_value = true, repeatable = false, required = false, show_default = true, given = false;
    std::function<void()> set_flag;
    Handler check;
    std::function<std::string()> check_default;  // outputs: why the default cannot be written
  };
  struct Positional {
    std::string metavar, help;
    Handler check;
    bool required = true;
  };
  CommandLine& add(Option o);
  CommandLine& count_of(std::string_view name, std::function<void(std::uint64_t)> store, std::string default_text,
                        std::uint64_t lo, std::uint64_t hi, bool unbounded, std::string_view metavar,
                        std::string_view help);
  Option* find(std::string_view name);

  std::string program_, about_, epilog_;
  std::vector<Option> options_;
  std::vector<Positional> positionals_;
  std::vector<Given> given_in_order_;
  std::vector<std::string>* rest_ = nullptr;
  std::string rest_metavar_, rest_help_;
};

// The exit status of a program whose work ended in an exception it did not
// expect (sysexits' EX_SOFTWARE): every program documents it beside its own.
inline constexpr int kExitInternal = 70;

// A program's main in one call: runs `work` and returns its status; an
// exception escaping it (a std::bad_alloc, a filesystem_error, a library's
// exception on a file it could not read) ends as one line
// "PROGRAM: internal error: WHAT" on `err` and kExitInternal, never as
// std::terminate's abort (an exception that is not a std::exception is
// reported as such). A worker thread's exception (caught by
// hal/kit/thread_guard.hpp's run_guarded, which names the thread) makes it
// kExitInternal too, after one more line with the count and the first.
int run_main(std::string_view program, const std::function<int()>& work, std::FILE* err = stderr) noexcept;

}  // namespace hal::kit

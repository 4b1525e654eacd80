#include "hal/kit/command_line.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <utility>

#include "hal/kit/number_text.hpp"
#include "hal/kit/thread_guard.hpp"

namespace hal::kit {
namespace {

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string parent_of(std::string_view path) {
  std::string p(path);
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const auto slash = p.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return p.substr(0, slash);
}

// Why `dir` cannot take a new entry ("" when it can).
std::string dir_problem(const std::string& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return "directory " + dir + " does not exist";
  if (!S_ISDIR(st.st_mode)) return dir + " is not a directory";
  if (::access(dir.c_str(), W_OK | X_OK) != 0) return "directory " + dir + " is not writable";
  // access() says yes to root everywhere, and nothing of /proc or a read-only
  // mount: a file made and removed is the proof.
  std::string probe = dir + "/.write-check-XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return "directory " + dir + " takes no new file: " + std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

// "a whole number >= 1", "a whole number in [1, 64]".
std::string count_text(std::uint64_t lo, std::uint64_t hi, bool unbounded) {
  if (unbounded) return "a whole number >= " + std::to_string(lo);
  return "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

std::string needs_number(const Bounds& b) {
  const std::string t = b.text();
  return t.empty() ? "needs a number" : "needs a number " + t;
}

// Splits "1,2,3" at the commas; an empty text is one empty field.
std::vector<std::string_view> split_commas(std::string_view v) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (;;) {
    const auto comma = v.find(',', start);
    parts.push_back(v.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return parts;
}

}  // namespace

bool Bounds::holds(double v) const noexcept {
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  return lo_ok && hi_ok;
}

std::string Bounds::text() const {
  const bool has_lo = lo > -std::numeric_limits<double>::infinity();
  const bool has_hi = hi < std::numeric_limits<double>::infinity();
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return (lo_open ? "> " : ">= ") + number_text(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + number_text(hi);
  return {};
}

std::string output_file_problem(std::string_view path) {
  if (path.empty()) return "an empty path";
  const std::string p(path);
  struct stat st {};
  if (::stat(p.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return "is a directory";
    if (::access(p.c_str(), W_OK) != 0) return std::string("cannot be written: ") + std::strerror(errno);
    return {};
  }
  return dir_problem(parent_of(p));
}

std::string output_dir_problem(std::string_view path) {
  if (path.empty()) return "an empty path";
  const std::string p(path);
  struct stat st {};
  if (::stat(p.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) return "exists and is not a directory";
    if (::access(p.c_str(), W_OK | X_OK) != 0) return "is not writable";
    return {};
  }
  return dir_problem(parent_of(p));
}

CommandLine::CommandLine(std::string program, std::string about)
    : program_(std::move(program)), about_(std::move(about)) {}

CommandLine& CommandLine::add(Option o) {
  options_.push_back(std::move(o));
  return *this;
}

CommandLine::Option* CommandLine::find(std::string_view name) {
  for (Option& o : options_) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

CommandLine& CommandLine::flag(std::string_view name, bool& out, std::string_view help) {
  Option o;
  o.name = name;
  o.help = help;
  o.takes_value = false;
  o.show_default = false;
  o.set_flag = [&out] { out = true; };
  return add(std::move(o));
}

CommandLine& CommandLine::off_switch(std::string_view name, bool& out, std::string_view help) {
  flag(name, out, help);
  options_.back().set_flag = [&out] { out = false; };
  return *this;
}

CommandLine& CommandLine::text(std::string_view name, std::string& out, std::string_view metavar,
                               std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.default_text = out;
  o.show_default = !out.empty();
  o.check = [&out](std::string_view v) -> std::string {
    if (v.empty()) return "needs a value that is not empty";
    out = v;
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::choice(std::string_view name, std::string& out, std::vector<std::string> choices,
                                 std::string_view help) {
  Option o;
  o.name = name;
  std::string list;
  for (const std::string& c : choices) list += (list.empty() ? "" : "|") + c;
  o.metavar = list;
  o.help = help;
  o.default_text = out;
  o.show_default = !out.empty();
  o.check = [&out, choices = std::move(choices), list](std::string_view v) -> std::string {
    if (std::find(choices.begin(), choices.end(), v) == choices.end()) return "needs one of " + list;
    out = v;
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::output_file(std::string_view name, std::string& out, std::string_view metavar,
                                      std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.default_text = out;
  o.show_default = !out.empty();
  o.check = [&out](std::string_view v) -> std::string {
    if (std::string why = output_file_problem(v); !why.empty()) return "cannot write the file there: " + why;
    out = v;
    return {};
  };
  o.check_default = [&out]() -> std::string {
    if (out.empty()) return {};
    const std::string why = output_file_problem(out);
    return why.empty() ? why : "cannot write the file there (the default): " + why;
  };
  return add(std::move(o));
}

CommandLine& CommandLine::output_dir(std::string_view name, std::string& out, std::string_view metavar,
                                     std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.default_text = out;
  o.show_default = !out.empty();
  o.check = [&out](std::string_view v) -> std::string {
    if (std::string why = output_dir_problem(v); !why.empty()) return "cannot write into that directory: " + why;
    out = v;
    return {};
  };
  o.check_default = [&out]() -> std::string {
    if (out.empty()) return {};
    const std::string why = output_dir_problem(out);
    return why.empty() ? why : "cannot write into that directory (the default): " + why;
  };
  return add(std::move(o));
}

CommandLine& CommandLine::count_of(std::string_view name, std::function<void(std::uint64_t)> store,
                                   std::string default_text, std::uint64_t lo, std::uint64_t hi, bool unbounded,
                                   std::string_view metavar, std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.default_text = std::move(default_text);
  o.check = [store = std::move(store), lo, hi, unbounded](std::string_view v) -> std::string {
    const auto n = parse_count(v);
    if (!n || *n < lo || *n > hi) return "needs " + count_text(lo, hi, unbounded);
    store(*n);
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::number(std::string_view name, double& out, Bounds bounds, std::string_view metavar,
                                 std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.default_text = number_text(out);
  o.check = [&out, bounds](std::string_view v) -> std::string {
    const auto x = parse_double(v);
    if (!x || !bounds.holds(*x)) return needs_number(bounds);
    out = *x;
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::number(std::string_view name, std::optional<double>& out, Bounds bounds,
                                 std::string_view metavar, std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.show_default = false;
  o.check = [&out, bounds](std::string_view v) -> std::string {
    const auto x = parse_double(v);
    if (!x || !bounds.holds(*x)) return needs_number(bounds);
    out = *x;
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::numbers(std::string_view name, std::span<double> out, Bounds bounds,
                                  std::string_view metavar, std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  for (const double v : out) o.default_text += (o.default_text.empty() ? "" : ",") + number_text(v);
  o.check = [out, bounds](std::string_view v) -> std::string {
    const auto parts = split_commas(v);
    const std::string want = "needs " + std::to_string(out.size()) + " numbers separated by commas" +
                             (bounds.text().empty() ? "" : ", each " + bounds.text());
    if (parts.size() != out.size()) return want;
    double parsed[16];
    if (parts.size() > std::size(parsed)) return "too many numbers";
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const auto x = parse_double(parts[i]);
      if (!x || !bounds.holds(*x)) return want;
      parsed[i] = *x;
    }
    std::copy(parsed, parsed + parts.size(), out.begin());
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::numbers(std::string_view name, std::vector<double>& out, std::size_t min_n,
                                  std::size_t max_n, Bounds bounds, std::string_view metavar, std::string_view help) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  for (const double v : out) o.default_text += (o.default_text.empty() ? "" : ",") + number_text(v);
  o.show_default = !out.empty();
  o.check = [&out, min_n, max_n, bounds](std::string_view v) -> std::string {
    const auto parts = split_commas(v);
    const std::string count =
        min_n == max_n ? std::to_string(min_n) : std::to_string(min_n) + " to " + std::to_string(max_n);
    const std::string want =
        "needs " + count + " numbers separated by commas" + (bounds.text().empty() ? "" : ", each " + bounds.text());
    if (parts.size() < min_n || parts.size() > max_n) return want;
    std::vector<double> parsed;
    for (const std::string_view p : parts) {
      const auto x = parse_double(p);
      if (!x || !bounds.holds(*x)) return want;
      parsed.push_back(*x);
    }
    out = std::move(parsed);
    return {};
  };
  return add(std::move(o));
}

CommandLine& CommandLine::value(std::string_view name, std::string_view metavar, std::string_view help,
                                Handler check) {
  Option o;
  o.name = name;
  o.metavar = metavar;
  o.help = help;
  o.show_default = false;
  o.check = std::move(check);
  return add(std::move(o));
}

CommandLine& CommandLine::repeated(std::string_view name, std::string_view metavar, std::string_view help,
                                   Handler check) {
  value(name, metavar, help, std::move(check));
  options_.back().repeatable = true;
  return *this;
}

CommandLine& CommandLine::required() {
  if (!options_.empty()) {
    options_.back().required = true;
    options_.back().show_default = false;
  }
  return *this;
}

CommandLine& CommandLine::hide_default() {
  if (!options_.empty()) options_.back().show_default = false;
  return *this;
}

CommandLine& CommandLine::positional(std::string_view metavar, std::string& out, std::string_view help,
                                     bool required) {
  return positional(
      metavar, help,
      [&out](std::string_view v) -> std::string {
        out = v;
        return {};
      },
      required);
}

CommandLine& CommandLine::positional(std::string_view metavar, std::string_view help, Handler check, bool required) {
  positionals_.push_back({std::string(metavar), std::string(help), std::move(check), required});
  return *this;
}

CommandLine& CommandLine::rest(std::string_view metavar, std::vector<std::string>& out, std::string_view help) {
  rest_ = &out;
  rest_metavar_ = metavar;
  rest_help_ = help;
  return *this;
}

CommandLine& CommandLine::epilog(std::string_view text) {
  epilog_ = text;
  return *this;
}

bool CommandLine::given(std::string_view name) const {
  for (const Option& o : options_) {
    if (o.name == name) return o.given;
  }
  return false;
}

int CommandLine::fail(std::string_view option, std::string_view what, std::optional<std::string_view> got,
                      std::FILE* err) const {
  const std::string o(option), w(what);
  if (got) {
    const std::string g(*got);
    std::fprintf(err, "%s: %s: %s (got '%s')\n", program_.c_str(), o.c_str(), w.c_str(), g.c_str());
  } else {
    std::fprintf(err, "%s: %s: %s\n", program_.c_str(), o.c_str(), w.c_str());
  }
  return 2;
}

std::string CommandLine::usage() const {
  std::string u = "usage: " + program_;
  for (const Option& o : options_) {
    if (o.required) u += " " + o.name + (o.takes_value ? " " + o.metavar : "");
  }
  for (const Positional& p : positionals_) u += p.required ? " " + p.metavar : " [" + p.metavar + "]";
  if (rest_ != nullptr) u += " [" + rest_metavar_ + "...]";
  u += " [options]\n";
  if (!about_.empty()) u += about_ + (about_.back() == '\n' ? "" : "\n");

  struct Row {
    std::string left, help;
  };
  std::vector<Row> rows;
  for (const Positional& p : positionals_) {
    if (!p.help.empty()) rows.push_back({p.metavar, p.help});
  }
  if (rest_ != nullptr && !rest_help_.empty()) rows.push_back({rest_metavar_ + "...", rest_help_});
  for (const Option& o : options_) {
    std::string help = o.help;
    if (o.show_default && !o.default_text.empty()) help += (help.empty() ? "" : " ") + ("(default " + o.default_text + ")");
    if (o.repeatable) help += " (may be repeated)";
    if (o.required) help += " (required)";
    rows.push_back({o.name + (o.takes_value ? " " + o.metavar : ""), help});
  }
  rows.push_back({"-h, --help", "print this text and exit"});
  constexpr std::size_t kMaxLeft = 24;
  std::size_t width = 0;
  for (const Row& r : rows) {
    if (r.left.size() <= kMaxLeft) width = std::max(width, r.left.size());
  }
  const std::string indent(2 + width + 2, ' ');
  for (const Row& r : rows) {
    std::string line = "  " + r.left;
    if (r.left.size() > width) {
      line += "\n" + indent;
    } else {
      line += std::string(width - r.left.size() + 2, ' ');
    }
    for (const char c : r.help) {
      line += c;
      if (c == '\n') line += indent;
    }
    u += line + "\n";
  }
  if (!epilog_.empty()) u += epilog_ + (epilog_.back() == '\n' ? "" : "\n");
  return u;
}

std::optional<int> CommandLine::parse(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::size_t next_positional = 0;
  bool options_done = false;
  auto take_positional = [&](std::string_view a) -> std::optional<int> {
    if (next_positional < positionals_.size()) {
      const Positional& p = positionals_[next_positional++];
      if (std::string why = p.check(a); !why.empty()) return fail(p.metavar, why, a, err);
      return std::nullopt;
    }
    if (rest_ != nullptr) {
      rest_->emplace_back(a);
      return std::nullopt;
    }
    return fail(a, "unexpected argument (see --help)", std::nullopt, err);
  };
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (options_done || a.size() < 2 || a[0] != '-' || (a[1] != '-' && a != "-h" && parse_double(a))) {
      // a positional (a negative number such as "-1" is one too: it has no option's form)
      if (auto rc = take_positional(a)) return rc;
      continue;
    }
    if (a == "--") {
      options_done = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      const std::string u = usage();
      std::fputs(u.c_str(), out);
      return 0;
    }
    const auto eq = a.find('=');
    const std::string_view name = a.substr(0, eq);
    Option* o = find(name);
    if (o == nullptr) return fail(name, "unknown option (see --help)", std::nullopt, err);
    if (o->given && !o->repeatable) return fail(name, "given more than once", std::nullopt, err);
    o->given = true;
    if (!o->takes_value) {
      if (eq != std::string_view::npos) return fail(name, "takes no value", a.substr(eq + 1), err);
      o->set_flag();
      given_in_order_.push_back({o->name, {}});
      continue;
    }
    std::string_view v;
    if (eq != std::string_view::npos) {
      v = a.substr(eq + 1);
    } else {
      const bool missing = i + 1 >= argc || std::string_view(argv[i + 1]).substr(0, 2) == "--";
      if (missing) return fail(name, "needs a value " + o->metavar, std::nullopt, err);
      v = argv[++i];
    }
    if (std::string why = o->check(v); !why.empty()) return fail(name, why, v, err);
    given_in_order_.push_back({o->name, std::string(v)});
  }
  for (const Option& o : options_) {
    if (o.required && !o.given) return fail(o.name, "is required (see --help)", std::nullopt, err);
    if (!o.given && o.check_default) {
      if (std::string why = o.check_default(); !why.empty()) return fail(o.name, why, o.default_text, err);
    }
  }
  for (std::size_t k = next_positional; k < positionals_.size(); ++k) {
    if (positionals_[k].required) return fail(positionals_[k].metavar, "is missing (see --help)", std::nullopt, err);
  }
  return std::nullopt;
}

namespace {
void copy_thread_failure_unknown(ThreadFailure& f) {
  std::snprintf(f.thread, sizeof f.thread, "%s", "?");
  std::snprintf(f.what, sizeof f.what, "%s", "not recorded yet");
}
}  // namespace

int run_main(std::string_view program, const std::function<int()>& work, std::FILE* err) noexcept {
  const int name_len = static_cast<int>(std::min<std::size_t>(program.size(), 200));
  {
    char name[64];
    std::snprintf(name, sizeof name, "%.*s", std::min(name_len, 63), program.data());
    set_thread_guard_program(name);
  }
  try {
    const int status = work();
    // A thread's work ended in an exception (each said so when it happened): not a clean run.
    if (const std::uint32_t failed = thread_failures(); failed > 0) {
      ThreadFailure first;
      if (!first_thread_failure(first)) copy_thread_failure_unknown(first);
      std::fprintf(err, "%.*s: internal error: %u thread%s failed, the first: %s (%s)\n", name_len, program.data(),
                   static_cast<unsigned>(failed), failed == 1 ? "" : "s", first.thread, first.what);
      std::fflush(err);
      return kExitInternal;
    }
    return status;
  } catch (const std::exception& e) {
    std::fprintf(err, "%.*s: internal error: %s\n", name_len, program.data(), e.what());
  } catch (...) {
    std::fprintf(err, "%.*s: internal error: an exception that is not a std::exception\n", name_len, program.data());
  }
  std::fflush(err);
  return kExitInternal;
}

}  // namespace hal::kit

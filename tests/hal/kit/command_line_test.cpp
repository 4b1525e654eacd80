#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/kit/command_line.hpp"

using hal::kit::Bounds;
using hal::kit::CommandLine;

namespace {

// What a parse printed on its two streams, and what it returned.
struct Outcome {
  std::optional<int> rc;
  std::string out, err;
};

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char b[512];
  std::size_t n;
  while ((n = std::fread(b, 1, sizeof b, f)) > 0) s.append(b, n);
  std::fclose(f);
  return s;
}

Outcome run(CommandLine& cl, const std::vector<const char*>& given) {
  std::vector<const char*> args{"prog"};
  for (const char* a : given) args.push_back(a);
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  Outcome o;
  o.rc = cl.parse(static_cast<int>(args.size()), args.data(), out, err);
  o.out = read_all(out);
  o.err = read_all(err);
  return o;
}

// A program with one of each kind of option.
struct Program {
  bool wind = false;
  std::string name, estimator = "fusion", out_file, out_dir, dataset, extra;
  int frames = 0;
  std::uint64_t seed = 1;
  double scale = 1.0;
  std::optional<double> standoff;
  std::array<double, 3> pose{2, 2, 0};
  std::vector<double> list;
  std::vector<std::string> faults;
  CommandLine cl{"prog", "does things"};

  Program() {
    cl.positional("DATASET", dataset, "the data")
        .positional("EXTRA", extra, "", false)
        .flag("--wind", wind, "wind on")
        .text("--name", name, "NAME", "the name")
        .required()
        .choice("--estimator", estimator, {"fusion", "truth"}, "which estimate")
        .count("--frames", frames, 0, 100, "N", "frames to do")
        .count("--seed", seed, 0, CommandLine::kNoLimit, "N", "the seed")
        .number("--scale", scale, Bounds::above(0), "S", "image size factor")
        .number("--standoff", standoff, Bounds::between(0.2, 3), "H", "camera height")
        .numbers("--pose", pose, Bounds::any(), "X,Y,YAW", "where it starts")
        .numbers("--list", list, 1, 3, Bounds::at_least(0), "A,B", "a few numbers")
        .output_file("--out", out_file, "FILE", "written at the end")
        .output_dir("--out-dir", out_dir, "DIR", "written into")
        .repeated("--fault", "KIND@T", "a fault", [this](std::string_view v) -> std::string {
          if (v.find('@') == std::string_view::npos) return "no '@T'";
          faults.emplace_back(v);
          return {};
        });
  }
};

}  // namespace

TEST_CASE("declared options are filled from the command line and the program goes on") {
  Program p;
  const Outcome o = run(p.cl, {"data", "--name", "DS2", "--wind", "--estimator=truth", "--frames", "100", "--seed",
                               "18446744073709551615", "--scale", "0.5", "--standoff", "0.8", "--pose", "1,-2.5,90",
                               "--list", "0,4", "--fault", "a@1", "--fault", "b@2", "more"});
  CHECK_FALSE(o.rc);
  CHECK(o.err.empty());
  CHECK(p.dataset == "data");
  CHECK(p.extra == "more");
  CHECK(p.name == "DS2");
  CHECK(p.wind);
  CHECK(p.estimator == "truth");
  CHECK(p.frames == 100);
  CHECK(p.seed == 18446744073709551615ull);
  CHECK(p.scale == 0.5);
  REQUIRE(p.standoff);
  CHECK(*p.standoff == 0.8);
  CHECK(p.pose == std::array<double, 3>{1, -2.5, 90});
  CHECK(p.list == std::vector<double>{0, 4});
  CHECK(p.faults == std::vector<std::string>{"a@1", "b@2"});
  CHECK(p.cl.given("--wind"));
  CHECK_FALSE(p.cl.given("--out"));
}

TEST_CASE("the options given are kept in the command line's order with their values") {
  Program p;
  REQUIRE_FALSE(run(p.cl, {"--fault", "a@1", "d", "--wind", "--name=x", "--fault", "b@2"}).rc);
  const auto& g = p.cl.given_in_order();
  REQUIRE(g.size() == 4);
  CHECK((g[0].name == "--fault" && g[0].value == "a@1"));
  CHECK((g[1].name == "--wind" && g[1].value.empty()));
  CHECK((g[2].name == "--name" && g[2].value == "x"));
  CHECK((g[3].name == "--fault" && g[3].value == "b@2"));
}

TEST_CASE("options not given keep their defaults") {
  Program p;
  const Outcome o = run(p.cl, {"--name", "x", "data"});
  CHECK_FALSE(o.rc);
  CHECK(p.estimator == "fusion");
  CHECK(p.seed == 1);
  CHECK(p.scale == 1.0);
  CHECK_FALSE(p.standoff);
  CHECK(p.pose == std::array<double, 3>{2, 2, 0});
  CHECK_FALSE(p.wind);
  CHECK(p.extra.empty());
}

TEST_CASE("--help prints the usage made from the declarations on stdout and exits 0") {
  Program p;
  const Outcome o = run(p.cl, {"--frames", "abc", "--help"});  // an error before --help is still an error
  CHECK(o.rc == 2);
  const Outcome h = run(p.cl, {"-h"});
  REQUIRE(h.rc == 0);
  CHECK(h.err.empty());
  CHECK(h.out.rfind("usage: prog --name NAME DATASET [EXTRA] [options]\ndoes things\n", 0) == 0);
  CHECK(h.out.find("--estimator fusion|truth") != std::string::npos);
  CHECK(h.out.find("which estimate (default fusion)") != std::string::npos);
  CHECK(h.out.find("the seed (default 1)") != std::string::npos);
  CHECK(h.out.find("where it starts (default 2,2,0)") != std::string::npos);
  CHECK(h.out.find("a fault (may be repeated)") != std::string::npos);
  CHECK(h.out.find("the name (required)") != std::string::npos);
  CHECK(h.out.find("camera height\n") != std::string::npos);  // no default: not given means none
}

TEST_CASE("every kind of bad argument is refused with the option, the reason and the value, exit 2") {
  struct Case {
    std::vector<const char*> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"d", "--name", "x", "--bogus"}, "prog: --bogus: unknown option (see --help)\n"},
      {{"d", "--name", "x", "--bogus=3"}, "prog: --bogus: unknown option (see --help)\n"},
      {{"d", "--name", "x", "-q"}, "prog: -q: unknown option (see --help)\n"},
      {{"d", "--name"}, "prog: --name: needs a value NAME\n"},
      {{"d", "--name", "--wind"}, "prog: --name: needs a value NAME\n"},
      {{"d", "--name", ""}, "prog: --name: needs a value that is not empty (got '')\n"},
      {{"d"}, "prog: --name: is required (see --help)\n"},
      {{"--name", "x"}, "prog: DATASET: is missing (see --help)\n"},
      {{"d", "e", "f", "--name", "x"}, "prog: f: unexpected argument (see --help)\n"},
      {{"d", "--name", "x", "--wind=1"}, "prog: --wind: takes no value (got '1')\n"},
      {{"d", "--name", "x", "--wind", "--wind"}, "prog: --wind: given more than once\n"},
      {{"d", "--name", "x", "--estimator", "ekf"}, "prog: --estimator: needs one of fusion|truth (got 'ekf')\n"},
      {{"d", "--name", "x", "--frames", "abc"}, "prog: --frames: needs a whole number in [0, 100] (got 'abc')\n"},
      {{"d", "--name", "x", "--frames", "-5"}, "prog: --frames: needs a whole number in [0, 100] (got '-5')\n"},
      {{"d", "--name", "x", "--frames", "101"}, "prog: --frames: needs a whole number in [0, 100] (got '101')\n"},
      {{"d", "--name", "x", "--frames", "2.5"}, "prog: --frames: needs a whole number in [0, 100] (got '2.5')\n"},
      {{"d", "--name", "x", "--seed", "99999999999999999999"},
       "prog: --seed: needs a whole number >= 0 (got '99999999999999999999')\n"},
      {{"d", "--name", "x", "--scale", "0"}, "prog: --scale: needs a number > 0 (got '0')\n"},
      {{"d", "--name", "x", "--scale", "nan"}, "prog: --scale: needs a number > 0 (got 'nan')\n"},
      {{"d", "--name", "x", "--scale", "1x"}, "prog: --scale: needs a number > 0 (got '1x')\n"},
      {{"d", "--name", "x", "--standoff", "5"}, "prog: --standoff: needs a number in [0.2, 3] (got '5')\n"},
      {{"d", "--name", "x", "--pose", "1,x,3"}, "prog: --pose: needs 3 numbers separated by commas (got '1,x,3')\n"},
      {{"d", "--name", "x", "--pose", "1,2"}, "prog: --pose: needs 3 numbers separated by commas (got '1,2')\n"},
      {{"d", "--name", "x", "--list", "1,-1"},
       "prog: --list: needs 1 to 3 numbers separated by commas, each >= 0 (got '1,-1')\n"},
      {{"d", "--name", "x", "--list", ""},
       "prog: --list: needs 1 to 3 numbers separated by commas, each >= 0 (got '')\n"},
      {{"d", "--name", "x", "--fault", "a@1", "--fault", "nothing"}, "prog: --fault: no '@T' (got 'nothing')\n"},
      {{"d", "--name", "x", "--out", "/nonexistent-dir/x.csv"},
       "prog: --out: cannot write the file there: directory /nonexistent-dir does not exist (got "
       "'/nonexistent-dir/x.csv')\n"},
      {{"d", "--name", "x", "--out", "/tmp"}, "prog: --out: cannot write the file there: is a directory (got '/tmp')\n"},
      {{"d", "--name", "x", "--out-dir", "/nonexistent-dir/run"},
       "prog: --out-dir: cannot write into that directory: directory /nonexistent-dir does not exist (got "
       "'/nonexistent-dir/run')\n"},
  };
  for (const Case& c : cases) {
    Program p;
    const Outcome o = run(p.cl, c.args);
    INFO(c.message);
    CHECK(o.rc == 2);
    CHECK(o.err == c.message);
    CHECK(o.out.empty());
  }
}

TEST_CASE("a refused number leaves its variable at the default") {
  Program p;
  CHECK(run(p.cl, {"d", "--name", "x", "--pose", "7,8,x"}).rc == 2);
  CHECK(p.pose == std::array<double, 3>{2, 2, 0});
  Program q;
  CHECK(run(q.cl, {"d", "--name", "x", "--frames", "500"}).rc == 2);
  CHECK(q.frames == 0);
}

TEST_CASE("a negative number and anything after -- are positionals") {
  CommandLine cl("prog");
  std::vector<std::string> rest;
  bool flag = false;
  cl.flag("--flag", flag, "").rest("ARG", rest, "");
  const Outcome o = run(cl, {"-1.5", "--", "--flag", "x"});
  CHECK_FALSE(o.rc);
  CHECK(rest == std::vector<std::string>{"-1.5", "--flag", "x"});
  CHECK_FALSE(flag);
}

TEST_CASE("an off switch clears its variable, a flag sets it") {
  CommandLine cl("prog");
  bool camera = true, laser = true, quiet = false;
  cl.off_switch("--no-camera", camera, "").off_switch("--no-laser", laser, "").flag("--quiet", quiet, "");
  CHECK_FALSE(run(cl, {"--no-camera", "--quiet"}).rc);
  CHECK_FALSE(camera);
  CHECK(laser);
  CHECK(quiet);
}

TEST_CASE("a value may begin with a dash when it is a number, or after =") {
  CommandLine cl("prog");
  double x = 0;
  std::string t;
  cl.number("--x", x, Bounds::any(), "X", "").text("--t", t, "T", "");
  CHECK_FALSE(run(cl, {"--x", "-2", "--t=--odd"}).rc);
  CHECK(x == -2);
  CHECK(t == "--odd");
}

TEST_CASE("an output file is writable when its directory is, and not when it is a directory") {
  char dir[] = "/tmp/command_line_test_XXXXXX";
  REQUIRE(::mkdtemp(dir) != nullptr);
  const std::string d = dir;
  CHECK(hal::kit::output_file_problem(d + "/new.csv").empty());
  CHECK(hal::kit::output_file_problem(d) == "is a directory");
  CHECK(hal::kit::output_file_problem(d + "/missing/new.csv") == "directory " + d + "/missing does not exist");
  CHECK(hal::kit::output_dir_problem(d).empty());
  CHECK(hal::kit::output_dir_problem(d + "/run").empty());
  CHECK(hal::kit::output_dir_problem(d + "/missing/run") == "directory " + d + "/missing does not exist");
  std::FILE* f = std::fopen((d + "/file").c_str(), "w");
  REQUIRE(f != nullptr);
  std::fclose(f);
  CHECK(hal::kit::output_file_problem(d + "/file").empty());
  CHECK(hal::kit::output_dir_problem(d + "/file") == "exists and is not a directory");
  CHECK(hal::kit::output_file_problem(d + "/file/x") == d + "/file is not a directory");
  CHECK(hal::kit::output_file_problem("relative-in-cwd.csv").empty() == (::access(".", W_OK) == 0));
  // /proc takes no new file, even from root (whom access() tells yes)
  CHECK(hal::kit::output_dir_problem("/proc/no-such-dir").rfind("directory /proc ", 0) == 0);
  CHECK_FALSE(hal::kit::output_file_problem("/proc/no-such-file").empty());
  if (::geteuid() != 0) {  // root writes anywhere
    REQUIRE(::chmod(dir, 0500) == 0);
    CHECK(hal::kit::output_file_problem(d + "/new.csv") == "directory " + d + " is not writable");
    ::chmod(dir, 0700);
  }
  std::remove((d + "/file").c_str());
  ::rmdir(dir);
}

TEST_CASE("an output's default is checked like a given one, and an empty default means none") {
  CommandLine cl("prog");
  std::string dir = "/nonexistent-dir/out", file;
  cl.output_dir("--out", dir, "DIR", "").output_file("--log", file, "FILE", "");
  const Outcome o = run(cl, {});
  CHECK(o.rc == 2);
  CHECK(o.err ==
        "prog: --out: cannot write into that directory (the default): directory /nonexistent-dir does not exist (got "
        "'/nonexistent-dir/out')\n");
  CommandLine ok("prog");
  std::string tmp = "/tmp", none;
  ok.output_dir("--out", tmp, "DIR", "").output_file("--log", none, "FILE", "");
  CHECK_FALSE(run(ok, {}).rc);
}

TEST_CASE("a check after parsing fails the same way") {
  CommandLine cl("prog");
  std::FILE* err = std::tmpfile();
  CHECK(cl.fail("--start", "is not inside the hold", "9,9,0", err) == 2);
  CHECK(cl.fail("--mission", "cannot be read", std::nullopt, err) == 2);
  CHECK(read_all(err) == "prog: --start: is not inside the hold (got '9,9,0')\nprog: --mission: cannot be read\n");
}

TEST_CASE("bounds say what they hold") {
  CHECK(Bounds::any().text().empty());
  CHECK(Bounds::at_least(0).text() == ">= 0");
  CHECK(Bounds::above(0).text() == "> 0");
  CHECK(Bounds::between(0.1, 5).text() == "in [0.1, 5]");
  CHECK(Bounds::above(0).holds(1e-9));
  CHECK_FALSE(Bounds::above(0).holds(0));
  CHECK(Bounds::between(0.1, 5).holds(5));
  CHECK_FALSE(Bounds::between(0.1, 5).holds(5.0001));
}

TEST_CASE("run_main returns the work's status, and an exception during the work as one line and exit 70") {
  std::FILE* err = std::tmpfile();
  CHECK(hal::kit::run_main("prog", [] { return 3; }, err) == 3);
  CHECK(read_all(err).empty());

  err = std::tmpfile();
  CHECK(hal::kit::run_main("prog", []() -> int { throw std::runtime_error("the dataset's frame 12 is truncated"); },
                           err) == hal::kit::kExitInternal);
  CHECK(read_all(err) == "prog: internal error: the dataset's frame 12 is truncated\n");

  err = std::tmpfile();
  CHECK(hal::kit::run_main("prog", []() -> int { throw std::bad_alloc(); }, err) == 70);
  CHECK(read_all(err) == "prog: internal error: std::bad_alloc\n");

  err = std::tmpfile();
  CHECK(hal::kit::run_main("prog", []() -> int { throw 42; }, err) == 70);
  CHECK(read_all(err) == "prog: internal error: an exception that is not a std::exception\n");
}

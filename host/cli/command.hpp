// Each subcommand lives in its own cmd_<name>.cpp and registers itself here;
// main.cpp parses the command line and runs the one that was chosen.
#pragma once

#include "accumcl/count.hpp"
#include "accumcl/error.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace accumcl::cli {

struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;  // returns the exit status
};

// Adds the subcommand to `root`, binding its options to state the runner owns.
using SubcommandSetup = std::function<Subcommand(CLI::App& root)>;

// `order` fixes where it appears in --help.
bool register_subcommand(int order, SubcommandSetup setup);

std::vector<std::pair<int, SubcommandSetup>>& subcommand_registry();

// --device N: a device index, 0 or more, as ACCUMCL_DEVICE takes it (-1, the
// default, is "not given": ACCUMCL_DEVICE, else the first CPU device).
inline CLI::Option* add_device_option(CLI::App& app, int& device) {
  const auto check = [](std::string& v) -> std::string {
    try {
      parse_count("--device", v, 0, 2147483647, "a device index");
      return "";
    } catch (const InputError& e) {  // CLI11 puts "--device: " in front
      return std::string(e.what()).substr(std::string_view("--device: ").size());
    }
  };
  return app.add_option("--device", device, "OpenCL device index (see accumcl devices)")
      ->type_name("N")
      ->check(CLI::Validator(check, "N"));
}

// Runs f(); an InputError it throws is rethrown with "OPTION: " in front, so
// the one line the user sees names the option that was wrong.
template <class F>
auto with_option(const char* option, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(std::string(option) + ": " + e.what());
  }
}

// Prints "accumcl: note: ..." to stderr (under MPI on rank 0 only: every
// rank would print the same line).
void note(const std::string& message);
// Prints "accumcl: warning: ..." to stderr (rank 0 only, as note()).
void warn(const std::string& message);
// False on the MPI ranks other than 0 (set by mpi_session.cpp): the lines
// every rank would print alike (notes, summaries) come from rank 0 alone.
extern bool g_prints_once;

// The one line and the exit status an exception stands for: the command's
// single translation of failures (main.cpp prints it; under MPI the failing
// rank does). 2 for InputError, 1 for every runtime failure.
int failure_status(const std::exception_ptr& failure, std::string& line);

// Thrown where a failure has already been reported (its line printed):
// main returns `status` and prints nothing more.
struct Exit {
  int status = 1;
};

}  // namespace accumcl::cli

#define ACCUMCL_CONCAT_INNER(a, b) a##b
#define ACCUMCL_CONCAT(a, b) ACCUMCL_CONCAT_INNER(a, b)
#define ACCUMCL_REGISTER_SUBCOMMAND(order, setup)                                  \
  static const bool ACCUMCL_CONCAT(accumcl_registered_, __LINE__) [[maybe_unused]] = \
      ::accumcl::cli::register_subcommand(order, setup)

// The `accumcl` command: parses the command line, runs one subcommand, and
// turns every failure into one line on stderr and an exit status:
// 0 success, 2 bad input, 1 runtime failure.
#include "command.hpp"
#include "mpi_session.hpp"

#include "accumcl/device.hpp"
#include "accumcl/output_file.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace {

std::string first_line(const std::string& s) {
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

// ACCUMCL_CACHE_LOG set and not empty: one note of where the command's
// programs came from (docs/performance.md, "The program cache").
void report_program_cache() {
  const char* log = std::getenv("ACCUMCL_CACHE_LOG");
  if (!log || !*log) return;
  const accumcl::ProgramCacheCounts c = accumcl::program_cache_counts();
  const std::string dir = accumcl::program_cache_dir();
  accumcl::cli::note("program cache " + (dir.empty() ? std::string("off") : "'" + dir + "'") + ": " +
                     std::to_string(c.from_cache) + " program(s) from stored binaries, " +
                     std::to_string(c.from_source) + " built from source (" + std::to_string(c.stored) +
                     " stored), " + std::to_string(c.passed_over) + " stored file(s) passed over");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace accumcl;
  // First, before OpenCL or OpenImageIO start threads (they inherit the mask).
  install_interrupt_cleanup("accumcl");
  cli::mpi::set_command_line(argc, argv);
  CLI::App app{"accumcl: accumulation-buffer and T-buffer motion blur on OpenCL"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show help for every subcommand");

  auto& registry = cli::subcommand_registry();
  std::stable_sort(registry.begin(), registry.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<cli::Subcommand> subs;
  for (auto& [order, setup] : registry) subs.push_back(setup(app));

  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const cli::Subcommand& s : subs) {
      known = known || s.app->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + s.app->get_name();
    }
    if (!known) {
      std::cerr << "accumcl: unknown subcommand '" << argv[1] << "' (choose from: " << names << ")\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "accumcl: " << first_line(e.what()) << " (see accumcl --help)\n";
    return 2;
  }

  try {
    for (const cli::Subcommand& s : subs)
      if (s.app->parsed()) {
        const int status = s.run();
        report_program_cache();
        return status;
      }
    std::cerr << "accumcl: no subcommand given (see accumcl --help)\n";
    return 2;
  } catch (...) {
    // A failure the interrupt caused (a child killed by the same Ctrl-C) is
    // not reported: the interrupt's thread ends the process with status 130.
    wait_if_interrupted();
    std::string line;
    const int status = cli::failure_status(std::current_exception(), line);
    if (!line.empty()) std::cerr << line << "\n";
    // Ends without exit()'s static destructors: a PoCL thread may still be
    // compiling a kernel the failed work had launched, and LLVM's pass
    // registry destroyed under it crashed the process (SIGSEGV after "out
    // of memory"). Every output was closed or removed during unwinding.
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    std::_Exit(status);
  }
}

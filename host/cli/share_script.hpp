// Python scripts that commands run (plot_filters.py, plot_study.py), found
// with no build-machine path compiled in, and run without a shell.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace accumcl::cli {

// Where the script `name` is: $ACCUMCL_SHARE_DIR (the folder that holds it,
// or a source tree with it in examples/), then relative to this executable:
// ../share/accumcl for an installed command (<prefix>/bin beside
// <prefix>/share, where CMake installs it) and share/accumcl beside it for the
// build tree (where CMake copies it when it configures). IoError when none.
std::filesystem::path share_script(const std::string& name);

// Runs `$ACCUMCL_PYTHON (default /usr/bin/python3) script args...` and waits;
// IoError naming `what` when it cannot start or exits non-zero.
void run_python(const std::filesystem::path& script, const std::vector<std::string>& args,
                const std::string& what);

}  // namespace accumcl::cli

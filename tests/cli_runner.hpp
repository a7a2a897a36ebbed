// Runs the built `accumcl` command and captures its exit status and output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace accumcl::testing {

struct CliResult {
  int status = -1;  // exit status; 128+N when killed by signal N
  std::string out;
  std::string err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh directory under the build tree for a test's files.
inline std::string temp_dir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(ACCUMCL_TEST_TMP) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// `args` is appended to the command verbatim (quote it yourself); `launcher`
// goes in front of the command ("mpirun -n 2", quoted by the caller).
inline CliResult run_cli(const std::string& args, const std::string& launcher = "") {
  static int counter = 0;
  const std::string dir = std::string(ACCUMCL_TEST_TMP) + "/cli";
  std::filesystem::create_directories(dir);
  const std::string base = dir + "/run" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string cmd = launcher + (launcher.empty() ? "" : " ") + "'" + ACCUMCL_CLI_PATH + "' " + args + " >'" + base +
                          ".out' 2>'" + base + ".err' </dev/null";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  if (WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  else if (WIFSIGNALED(raw)) r.status = 128 + WTERMSIG(raw);
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::filesystem::remove(base + ".out");
  std::filesystem::remove(base + ".err");
  return r;
}

}  // namespace accumcl::testing

// Runs the built `accumcl` command and captures its exit status and output.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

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

// Starts `argv` (argv[0] a path) with SIGINT, SIGTERM and SIGHUP at their
// defaults and unblocked, as a shell's foreground job has them, stdout to
// /dev/null and stderr into err_path; the child's pid, or -1.
inline pid_t spawn_with_default_signals(std::vector<std::string> argv, const std::string& err_path) {
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

}  // namespace accumcl::testing

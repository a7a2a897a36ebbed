#include "share_script.hpp"

#include "accumcl/error.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

extern char** environ;

namespace accumcl::cli {

namespace fs = std::filesystem;

fs::path share_script(const std::string& name) {
  std::vector<fs::path> candidates;
  if (const char* share = std::getenv("ACCUMCL_SHARE_DIR"); share && *share) {
    candidates.push_back(fs::path(share) / name);
    candidates.push_back(fs::path(share) / "examples" / name);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bin = exe.parent_path();
    candidates.push_back(bin.parent_path() / "share" / "accumcl" / name);
    candidates.push_back(bin / "share" / "accumcl" / name);
  }
  for (const fs::path& p : candidates)
    if (fs::is_regular_file(p)) return p;
  throw IoError("cannot find " + name + " (set ACCUMCL_SHARE_DIR to the folder that holds it)");
}

void run_python(const fs::path& script, const std::vector<std::string>& args,
                const std::string& what) {
  const char* env_python = std::getenv("ACCUMCL_PYTHON");
  const std::string python = env_python && *env_python ? env_python : "/usr/bin/python3";
  const std::string script_s = script.string();
  std::vector<char*> argv{const_cast<char*>(python.c_str()), const_cast<char*>(script_s.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // The script's stderr goes to a file: on failure the user gets its last
  // line (say "ModuleNotFoundError: No module named 'matplotlib'") in our one
  // line instead of a traceback.
  const fs::path err = fs::temp_directory_path() / ("accumcl-python-" + std::to_string(::getpid()) + ".err");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  // The command blocks the interrupt signals in its threads
  // (install_interrupt_cleanup); the script gets them as usual.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw IoError("cannot run " + python + " for " + what + ": " + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw IoError("waiting for " + python + " failed");
  std::string last;
  {
    std::ifstream in(err);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) last = line;
  }
  std::error_code ec;
  fs::remove(err, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw IoError(what + " with " + python + " " + script_s + " failed" +
                  (last.empty() ? std::string() : ": " + last) +
                  " (python3-matplotlib installed?)");
}

}  // namespace accumcl::cli

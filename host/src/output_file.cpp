#include "accumcl/output_file.hpp"

#include "accumcl/error.hpp"

#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <utility>
#include <thread>

namespace accumcl {
namespace fs = std::filesystem;

namespace {

// The temporary files of the writes under way. Never destroyed: the
// interrupt's thread may use it while the process exits.
struct Registry {
  std::mutex m;
  std::condition_variable cv;
  std::set<std::string> temps;  // made or about to be made, not yet renamed or removed
  std::set<std::string> scratch;  // ScratchFile paths alive
  int writing = 0;              // writes inside their write() call
  bool exiting = false;         // an interrupt arrived: no new write starts
};
Registry& registry() {
  static Registry* r = new Registry;
  return *r;
}

std::atomic<bool> g_interrupted{false};
std::atomic<bool> g_leaving{false};  // ignore_interrupts()
std::atomic<bool> g_rank{false};     // interrupts_as_rank()
std::atomic<bool> g_rank_prints{true};
const char* g_program = "accumcl";

// A writer stopped by an interrupt waits here for the interrupt's thread to
// end the process (throwing instead would let the command report a failure).
[[noreturn]] void park() {
  for (;;) std::this_thread::sleep_for(std::chrono::hours(1));
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

[[noreturn]] void on_interrupt(int sig) {
  g_interrupted = true;
  Registry& r = registry();
  std::unique_lock lock(r.m);
  r.exiting = true;
  // A write under way finishes (and is renamed into place) or is removed
  // below; the lock, held from here to _exit, keeps any other from starting.
  // (A rank of an MPI job does not wait: its launcher kills it soon after.)
  if (!g_rank)
    r.cv.wait_for(lock, std::chrono::seconds(kInterruptGraceSeconds), [&] { return r.writing == 0; });
  int removed = 0;
  for (const std::string& t : r.temps)
    if (::unlink(t.c_str()) == 0) ++removed;
  for (const std::string& t : r.scratch) ::unlink(t.c_str());
  // Lines the command printed for finished work, unless a thread is inside
  // a print now (waiting for it could wait for ever).
  if (::ftrylockfile(stdout) == 0) {
    ::fflush_unlocked(stdout);
    ::funlockfile(stdout);
  }
  std::string line = ::isatty(STDERR_FILENO) ? "\n" : "";  // past a progress bar
  line += std::string(g_program) + ": interrupted by " + signal_name(sig) +
          ": the outputs already written are complete";
  if (removed > 0) line += ", " + std::to_string(removed) + " partial file" + (removed == 1 ? "" : "s") + " removed";
  line += "\n";
  if (!g_rank || g_rank_prints) {
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, line.data(), line.size());
  }
  ::_exit(130);
}

// Test-only: ACCUMCL_TEST_WRITE_PAUSE_MS=N (1 to 600000, digits only; else
// no pause) makes every write wait N ms once its temporary file is complete,
// before it is renamed into place, while it still counts as under way: the
// interrupt tests' moment "while a file is being written", held for as long
// as they need (docs/reliability.md, "Interrupt guarantees and their tests").
std::chrono::milliseconds test_write_pause() {
  static const std::chrono::milliseconds pause = [] {
    const char* env = std::getenv("ACCUMCL_TEST_WRITE_PAUSE_MS");
    if (!env || !*env || std::strlen(env) > 6) return std::chrono::milliseconds(0);
    for (const char* c = env; *c; ++c)
      if (*c < '0' || *c > '9') return std::chrono::milliseconds(0);
    const long ms = std::strtol(env, nullptr, 10);
    return std::chrono::milliseconds(ms <= 600000 ? ms : 0);
  }();
  return pause;
}

}  // namespace

void write_file_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  const fs::path final_path(path);
  const fs::path dir = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
  std::error_code ec;
  // rename() would fail only after the whole write, and with a message of
  // no help ("Is a directory" at best).
  if (fs::is_directory(final_path, ec)) throw IoError(path + ": is a directory, not a file name");
  if (!fs::exists(dir, ec)) fs::create_directories(dir, ec);
  static std::atomic<unsigned> counter{0};
  std::string name = ".";
  name += final_path.stem().string();
  name += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  name += final_path.extension().string();
  const std::string tmp = (dir / name).string();

  Registry& r = registry();
  {
    std::unique_lock lock(r.m);
    if (r.exiting) {
      lock.unlock();
      park();
    }
    r.temps.insert(tmp);
    ++r.writing;
  }
  std::exception_ptr failure;
  try {
    write(tmp);
    if (const auto pause = test_write_pause(); pause.count() > 0) std::this_thread::sleep_for(pause);
  } catch (...) {
    failure = std::current_exception();
  }
  std::unique_lock lock(r.m);
  --r.writing;
  r.cv.notify_all();
  if (failure) {
    fs::remove(tmp, ec);
    r.temps.erase(tmp);
    if (r.exiting) {
      lock.unlock();
      park();
    }
    lock.unlock();
    std::rethrow_exception(failure);
  }
  fs::rename(tmp, final_path, ec);
  r.temps.erase(tmp);
  if (ec) {
    // The rename's error, not the clean-up's (which once made it "Success").
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot rename temporary file into place (" + why + ")");
  }
}

ScratchFile::ScratchFile(std::string path) : path_(std::move(path)) {
  Registry& r = registry();
  std::lock_guard lock(r.m);
  r.scratch.insert(path_);
}

ScratchFile::~ScratchFile() {
  Registry& r = registry();
  std::lock_guard lock(r.m);
  ::unlink(path_.c_str());
  r.scratch.erase(path_);
}

void write_text_atomically(const std::string& path, std::string_view text) {
  write_file_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write " + path + " (cannot create " + tmp + ": " + std::strerror(errno) + ")");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) throw IoError("writing " + path + " failed (disk full?)");
  });
}

void install_interrupt_cleanup(const char* program) {
  static std::once_flag once;
  std::call_once(once, [program] {
    g_program = program;
    sigset_t set;
    sigemptyset(&set);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      // One the parent had ignored stays ignored (nohup, a shell's `cmd &`).
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
      sigaddset(&set, sig);
    }
    if (::pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) return;
    registry();
    std::thread([set] {
      for (;;) {
        int sig = 0;
        if (::sigwait(&set, &sig) != 0 || g_leaving) continue;
        on_interrupt(sig);
      }
    }).detach();
  });
}

void ignore_interrupts() { g_leaving = true; }

void interrupts_as_rank(bool prints) {
  g_rank_prints = prints;
  g_rank = true;
}

bool interrupted() { return g_interrupted; }

void wait_if_interrupted() {
  if (g_interrupted) park();
}

}  // namespace accumcl

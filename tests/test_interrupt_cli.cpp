// Ctrl-C (SIGINT), SIGTERM and SIGHUP during `accumcl render`, `resample`
// and `accum`: the command exits 130 with one line, leaves no temporary
// file, and every output present is complete. The signals are sent at
// several moments of a multi-frame job: while a frame is being written,
// after a few frames, after many. "While a frame is being written" is held
// open by the test-only ACCUMCL_TEST_WRITE_PAUSE_MS (host/src/output_file.cpp):
// every write waits that long once its temporary file is complete, before it
// is renamed, so that a temporary file seen in the folder is a write still
// under way for that long, not a moment of microseconds caught by polling.
// A pause beyond the 2 s grace period forces the path where the write is
// removed. A signal ignored at start (nohup, `cmd &`) stays ignored.
#include "accumcl/image_io.hpp"
#include "accumcl/output_file.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <vector>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::slurp;
using testing::temp_dir;

// Starts `accumcl args...` with the signals at their defaults and unblocked
// (as a shell's foreground job has them), stderr into err_path.
pid_t spawn_cli(const std::vector<std::string>& args, const std::string& err_path) {
  std::vector<std::string> all{ACCUMCL_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = testing::spawn_with_default_signals(all, err_path);
  EXPECT_GT(pid, 0);
  return pid;
}

// spawn_cli with ACCUMCL_TEST_WRITE_PAUSE_MS=pause_ms in its environment.
pid_t spawn_cli_pausing(const std::vector<std::string>& args, const std::string& err_path, int pause_ms) {
  ::setenv("ACCUMCL_TEST_WRITE_PAUSE_MS", std::to_string(pause_ms).c_str(), 1);
  const pid_t pid = spawn_cli(args, err_path);
  ::unsetenv("ACCUMCL_TEST_WRITE_PAUSE_MS");
  return pid;
}

struct Listing {
  int finished = 0;   // names without ".tmp"
  bool temp = false;  // a temporary file is there
};
Listing list(const std::string& dir) {
  Listing l;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().find(".tmp") != std::string::npos) l.temp = true;
    else ++l.finished;
  }
  return l;
}

// When to send the signal (the folder is polled every 0.2 ms). Writing: the
// job runs with every write paused for kWritePauseMs, so the write whose
// temporary file is seen is under way for that long.
enum class Moment { Writing, AfterFrames };
constexpr int kWritePauseMs = 300;
struct Case {
  int signal;
  Moment moment;
  int frames;  // AfterFrames: this many finished; Writing: a temporary file seen after at least this many
};

// Runs the job, signals it at the case's moment, and checks what it left.
void interrupt_and_check(const std::vector<std::string>& args, const std::string& out_dir, const Case& c,
                         int width, int height, int total_frames) {
  const std::string err = out_dir + ".err";
  const pid_t pid = c.moment == Moment::Writing ? spawn_cli_pausing(args, err, kWritePauseMs) : spawn_cli(args, err);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool exited_early = false;
  int status = 0;
  Listing at_signal;
  for (;;) {
    const Listing l = list(out_dir);
    const bool now = c.moment == Moment::Writing ? (l.temp && l.finished >= c.frames) : l.finished >= c.frames;
    at_signal = l;
    if (now) break;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited_early = true;
      break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the moment never came";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_FALSE(exited_early) << "the job ended before the signal (status " << status << "): " << slurp(err);
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pid, c.signal), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  const std::string message = slurp(err);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << message;
  // One line naming the signal.
  EXPECT_NE(message.find(std::string("interrupted by SIG") + sigabbrev_np(c.signal)), std::string::npos) << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;

  // No temporary file; every output complete (it reads, at the right size).
  int present = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out_dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "left behind: " << name;
    const Image img = read_image(e.path().string());
    EXPECT_EQ(img.width, width) << name;
    EXPECT_EQ(img.height, height) << name;
    ++present;
  }
  EXPECT_GE(present, c.frames);
  EXPECT_LT(present, total_frames) << "the job was not interrupted";
  if (c.moment == Moment::Writing) {
    // The write under way (kWritePauseMs, within the grace period) was
    // finished and renamed into place, none after it started, nothing was
    // removed, and the command did not wait out the grace period.
    EXPECT_EQ(present, at_signal.finished + 1);
    EXPECT_EQ(message.find("removed"), std::string::npos) << message;
    EXPECT_LT(took, kInterruptGraceSeconds) << message;
  }
}

const char* kWheel = R"({"width": 96, "height": 64, "frames": [0, 399], "background": [0.1, 0.1, 0.1],
  "objects": [{"type": "wheel", "center": [48, 32], "radius": 30, "spokes": 8, "spoke_width": 4,
               "rim_width": 4, "motion": {"angular_velocity": 0.05}}]})";

TEST(InterruptCli, RenderLeavesNoPartialFileAndEveryFrameComplete) {
  const std::string dir = temp_dir("interrupt_render");
  const std::string scene = dir + "/wheel.json";
  std::ofstream(scene) << kWheel;
  const std::vector<Case> cases = {{SIGINT, Moment::Writing, 0},
                                   {SIGINT, Moment::AfterFrames, 3},
                                   {SIGTERM, Moment::Writing, 5},
                                   {SIGHUP, Moment::AfterFrames, 12}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    const std::string out = dir + "/out" + std::to_string(i);
    interrupt_and_check({"render", scene, "--out", out + "/w.####.exr", "--samples", "8", "--quiet"}, out,
                        cases[i], 96, 64, 400);
  }
  // A frame finished before the interrupt is the frame a whole run writes.
  const auto r = run_cli("render '" + scene + "' --frames 2 --out '" + dir + "/ref.exr' --samples 8 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_image(dir + "/out1/w.0002.exr").pixels, read_image(dir + "/ref.exr").pixels);
}

TEST(InterruptCli, ResampleLeavesNoPartialFileAndEveryFrameComplete) {
  const std::string dir = temp_dir("interrupt_resample");
  const std::string scene = dir + "/wheel.json";
  std::ofstream(scene) << kWheel;
  auto r = run_cli("render '" + scene + "' --frames 0-23 --out '" + dir + "/in/w.####.exr' --filter comb "
                   "--spatial-samples 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  // 24 inputs at 1 fps upsampled to 20 fps: 461 outputs, each a mix of two.
  const std::vector<Case> cases = {{SIGINT, Moment::Writing, 0},
                                   {SIGINT, Moment::AfterFrames, 20},
                                   {SIGTERM, Moment::Writing, 6}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    const std::string out = dir + "/out" + std::to_string(i);
    interrupt_and_check({"resample", "--in", dir + "/in/w.####.exr", "--in-rate", "1", "--out",
                         out + "/r.####.png", "--out-rate", "20", "--filter", "box:width=40", "--quiet"},
                        out, cases[i], 96, 64, 461);
  }
}

// `filters --plot` writes the curves for its plot script into a scratch CSV
// in the temporary folder; an interrupt while the script runs removes it
// (ScratchFile, accumcl/output_file.hpp).
TEST(InterruptCli, FiltersPlotLeavesNoScratchFile) {
  const std::string dir = temp_dir("interrupt_filters");
  auto scratch_present = [&] {
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
      if (e.path().filename().string().rfind("accumcl-filters-", 0) == 0) return true;
    return false;
  };
  ::setenv("TMPDIR", dir.c_str(), 1);
  const pid_t pid = spawn_cli({"filters", "--filter", "gaussian", "--plot", dir + "/p.png"}, dir + "/err");
  ::unsetenv("TMPDIR");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  while (!scratch_present()) {
    ASSERT_NE(::waitpid(pid, &status, WNOHANG), pid) << "ended before its CSV was seen: " << slurp(dir + "/err");
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no scratch CSV appeared";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(dir + "/err");
  EXPECT_FALSE(scratch_present());
}

// Waits until a temporary file is in `dir` (a write under way), failing the
// test if `pid` ends first or nothing comes within a minute.
::testing::AssertionResult wait_for_write(const std::string& dir, pid_t pid, const std::string& err, Listing* at) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  for (;;) {
    *at = list(dir);
    if (at->temp) return ::testing::AssertionSuccess();
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return ::testing::AssertionFailure() << "ended before any write was seen (status " << status << "): " << slurp(err);
    if (std::chrono::steady_clock::now() > deadline) return ::testing::AssertionFailure() << "no write was seen";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

std::string write_wheel(const std::string& dir) {
  const std::string scene = dir + "/wheel.json";
  std::ofstream(scene) << kWheel;
  return scene;
}

// docs/reliability.md: a write under way gets kInterruptGraceSeconds to
// finish; one that takes longer is removed and the line counts it. The
// writes pause 5 s here, so the one seen is still under way when the grace
// period ends.
TEST(InterruptCli, AWriteLongerThanTheGracePeriodIsRemovedAndCounted) {
  const std::string dir = temp_dir("interrupt_grace");
  const std::string scene = write_wheel(dir);
  const std::string out = dir + "/out";
  const pid_t pid = spawn_cli_pausing({"render", scene, "--out", out + "/w.####.exr", "--samples", "4", "--quiet"},
                                      dir + "/err", 5000);
  ASSERT_GT(pid, 0);
  Listing at;
  ASSERT_TRUE(wait_for_write(out, pid, dir + "/err", &at));
  EXPECT_EQ(at.finished, 0);  // the first frame's write: every write takes 5 s
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(slurp(dir + "/err"),
            "accumcl: interrupted by SIGTERM: the outputs already written are complete, 1 partial file removed\n");
  // It waited out the grace period, and no longer than the write would have.
  EXPECT_GE(took, kInterruptGraceSeconds - 0.05);
  EXPECT_LT(took, 4.5);
  // Neither the temporary file nor the frame under its final name is left.
  EXPECT_TRUE(fs::is_empty(out)) << fs::directory_iterator(out)->path();
}

// docs/reliability.md: a signal ignored when the command started (nohup
// ignores SIGHUP, a non-interactive shell's `cmd &` SIGINT) stays ignored;
// the others still stop it. /bin/sh's `trap '' SIG` ignores the signal and
// exec keeps it ignored, as nohup does.
pid_t spawn_ignoring(const std::string& ignored, const std::vector<std::string>& args, const std::string& err) {
  std::vector<std::string> all{"/bin/sh", "-c", "trap '' " + ignored + "; exec \"$0\" \"$@\"", ACCUMCL_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  ::setenv("ACCUMCL_TEST_WRITE_PAUSE_MS", "300", 1);
  const pid_t pid = testing::spawn_with_default_signals(all, err);
  ::unsetenv("ACCUMCL_TEST_WRITE_PAUSE_MS");
  return pid;
}

TEST(InterruptCli, ASignalIgnoredAtStartStaysIgnored) {
  const std::string dir = temp_dir("interrupt_ignored");
  const std::string scene = write_wheel(dir);
  // SIGINT and SIGHUP ignored at start, both sent while the first of three
  // frames is written (each write pauses 300 ms): the job runs to its end.
  {
    const std::string out = dir + "/a";
    const pid_t pid =
        spawn_ignoring("INT HUP", {"render", scene, "--frames", "0-2", "--out", out + "/w.####.exr", "--samples", "4",
                                   "--quiet"}, dir + "/a.err");
    ASSERT_GT(pid, 0);
    Listing at;
    ASSERT_TRUE(wait_for_write(out, pid, dir + "/a.err", &at));
    ASSERT_EQ(::kill(pid, SIGINT), 0);
    ASSERT_EQ(::kill(pid, SIGHUP), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0) << slurp(dir + "/a.err");
    EXPECT_EQ(slurp(dir + "/a.err"), "");
    EXPECT_EQ(list(out).finished, 3);
    EXPECT_FALSE(list(out).temp);
  }
  // SIGINT ignored, then SIGTERM (at its default) stops the job as usual.
  {
    const std::string out = dir + "/b";
    const pid_t pid = spawn_ignoring("INT", {"render", scene, "--out", out + "/w.####.exr", "--samples", "4", "--quiet"},
                                     dir + "/b.err");
    ASSERT_GT(pid, 0);
    Listing at;
    ASSERT_TRUE(wait_for_write(out, pid, dir + "/b.err", &at));
    ASSERT_EQ(::kill(pid, SIGINT), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "SIGINT, ignored at start, stopped it: " << slurp(dir + "/b.err");
    ASSERT_EQ(::kill(pid, SIGTERM), 0);
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 130);
    EXPECT_EQ(slurp(dir + "/b.err"), "accumcl: interrupted by SIGTERM: the outputs already written are complete\n");
    EXPECT_FALSE(list(out).temp);
  }
}

// docs/reliability.md: `accum` (like every command) exits 130 with one line
// on Ctrl-C. Its first RETURN is being written (paused 500 ms) when SIGINT
// comes: that file is finished, the second RETURN is never written.
TEST(InterruptCli, AccumExits130WithOneLine) {
  const std::string dir = temp_dir("interrupt_accum");
  const std::string in = dir + "/in.exr";
  write_image(in, Image(32, 16, 3, 0.25f));
  const std::string out = dir + "/out";
  fs::create_directories(out);
  const pid_t pid = spawn_cli_pausing({"accum", "clear:0", "accum:0.5:" + in, "accum:0.5:" + in,
                                       "return:1:" + out + "/first.exr", "return:2:" + out + "/second.exr"},
                                      dir + "/err", 500);
  ASSERT_GT(pid, 0);
  Listing at;
  ASSERT_TRUE(wait_for_write(out, pid, dir + "/err", &at));
  ASSERT_EQ(at.finished, 0);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(slurp(dir + "/err"), "accumcl: interrupted by SIGINT: the outputs already written are complete\n");
  EXPECT_FALSE(list(out).temp);
  EXPECT_FALSE(fs::exists(out + "/second.exr"));
  ASSERT_TRUE(fs::exists(out + "/first.exr"));
  const Image first = read_image(out + "/first.exr");
  ASSERT_EQ(first.pixels.size(), 32u * 16u * 3u);
  for (float v : first.pixels) ASSERT_EQ(v, 0.25f);  // 0.5*0.25 + 0.5*0.25, RETURN 1
}

}  // namespace
}  // namespace accumcl

// Ctrl-C (SIGINT), SIGTERM and SIGHUP during `accumcl render` and
// `accumcl resample`: the command exits 130 with one line, leaves no temporary
// file, and every output present is complete. The signals are sent at
// several moments of a multi-frame job: while a frame is being written (a
// temporary file seen in the folder), after a few frames, after many.
#include "accumcl/image_io.hpp"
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

// When to send the signal (the folder is polled every 0.2 ms).
enum class Moment { Writing, AfterFrames };
struct Case {
  int signal;
  Moment moment;
  int frames;  // AfterFrames: this many finished; Writing: a temporary file seen after at least this many
};

// Runs the job, signals it at the case's moment, and checks what it left.
void interrupt_and_check(const std::vector<std::string>& args, const std::string& out_dir, const Case& c,
                         int width, int height, int total_frames) {
  const std::string err = out_dir + ".err";
  const pid_t pid = spawn_cli(args, err);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool exited_early = false;
  int status = 0;
  for (;;) {
    const Listing l = list(out_dir);
    const bool now = c.moment == Moment::Writing ? (l.temp && l.finished >= c.frames) : l.finished >= c.frames;
    if (now) break;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited_early = true;
      break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the moment never came";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_FALSE(exited_early) << "the job ended before the signal (status " << status << "): " << slurp(err);
  ASSERT_EQ(::kill(pid, c.signal), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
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
                                   {SIGTERM, Moment::Writing, 40}};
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

}  // namespace
}  // namespace accumcl

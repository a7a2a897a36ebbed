// The on-disk cache of built programs (Device::program, program_cache_dir):
// a program built once is stored under its key and later builds start from
// the stored binary; the kernels it gives compute what the program built
// from source computes; a corrupt file, a binary the driver refuses, a
// directory that cannot be made or written, and an empty ACCUMCL_CACHE_DIR
// all fall back to building from source without a word.
#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace accumcl {
namespace {

namespace fs = std::filesystem;

// Sets ACCUMCL_CACHE_DIR for one test and restores it after.
class CacheDir {
 public:
  explicit CacheDir(const std::string& value) {
    if (const char* old = std::getenv("ACCUMCL_CACHE_DIR")) old_ = old;
    had_ = std::getenv("ACCUMCL_CACHE_DIR") != nullptr;
    ::setenv("ACCUMCL_CACHE_DIR", value.c_str(), 1);
  }
  ~CacheDir() {
    if (had_) ::setenv("ACCUMCL_CACHE_DIR", old_.c_str(), 1);
    else ::unsetenv("ACCUMCL_CACHE_DIR");
  }

 private:
  std::string old_;
  bool had_ = false;
};

std::vector<fs::path> cache_files(const std::string& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".clbin") out.push_back(e.path());
  return out;
}

// A small program, unique to this test binary (so no other test's cache
// entry is found), that computes out[i] = a * x[i] + i in float.
const char* kSource = R"CL(
#pragma OPENCL FP_CONTRACT OFF
__kernel void axpi(__global const float* x, __global float* out, float a) {
  const size_t i = get_global_id(0);
  out[i] = a * x[i] + (float)i;  // test_program_cache
}
)CL";

std::vector<float> run_axpi(const Device& d, const cl::Program& p) {
  std::vector<float> x(1000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.001f * static_cast<float>(i * i % 997);
  cl::Buffer bx(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, x.size() * 4, x.data());
  cl::Buffer bo(d.context(), CL_MEM_WRITE_ONLY, x.size() * 4);
  cl::Kernel k(p, "axpi");
  k.setArg(0, bx);
  k.setArg(1, bo);
  k.setArg(2, 1.7f);
  d.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(x.size()));
  std::vector<float> out(x.size());
  d.queue().enqueueReadBuffer(bo, CL_TRUE, 0, out.size() * 4, out.data());
  return out;
}

// The expected values, from the definition (float, no contraction): a x + i,
// or a x - i with `minus`.
std::vector<float> expected_axpi(bool minus = false) {
  std::vector<float> out(1000);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const volatile float x = 0.001f * static_cast<float>(i * i % 997);
    const volatile float ax = 1.7f * x;
    out[i] = minus ? ax - static_cast<float>(i) : ax + static_cast<float>(i);
  }
  return out;
}

// Device::program takes kernel files; the test's own source goes through
// ACCUMCL_KERNEL_DIR (kernel_source reads files from there).
std::string kernel_dir() {
  const std::string dir = testing::temp_dir("program_cache_kernels");
  std::ofstream(dir + "/axpi.cl") << kSource;
  return dir;
}

std::string slurp_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A cache file's parts: the magic and key lines, the checksum line, the binary.
struct Entry {
  std::string head, checksum, binary;
};
Entry split_entry(const std::string& file) {
  const std::size_t key_end = file.find('\n', file.find('\n') + 1) + 1;
  const std::size_t head_end = file.find('\n', key_end) + 1;
  return {file.substr(0, key_end), file.substr(key_end, head_end - key_end), file.substr(head_end)};
}
// The magic and key lines of `head`, a right checksum (FNV-1a, as the cache
// computes it) of `binary`, and `binary`: an entry every check of the file
// itself passes.
std::string entry_with(const std::string& head, const std::string& binary) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : binary) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buf[18];
  std::snprintf(buf, sizeof buf, "%016llx\n", static_cast<unsigned long long>(h));
  return head + buf + binary;
}

// What program_cache_counts() gained since `before`.
ProgramCacheCounts since(const ProgramCacheCounts& before) {
  const ProgramCacheCounts now = program_cache_counts();
  return {now.from_cache - before.from_cache, now.from_source - before.from_source, now.stored - before.stored,
          now.passed_over - before.passed_over};
}
::testing::AssertionResult counts_are(const ProgramCacheCounts& c, int from_cache, int from_source, int stored,
                                      int passed_over) {
  if (c.from_cache == from_cache && c.from_source == from_source && c.stored == stored &&
      c.passed_over == passed_over)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "from cache " << c.from_cache << ", from source " << c.from_source
                                       << ", stored " << c.stored << ", passed over " << c.passed_over
                                       << " (want " << from_cache << ", " << from_source << ", " << stored
                                       << ", " << passed_over << ")";
}

TEST(ProgramCache, DirectoryFromTheEnvironment) {
  {
    CacheDir c("/some/where");
    EXPECT_EQ(program_cache_dir(), "/some/where");
  }
  {
    CacheDir c("");
    EXPECT_EQ(program_cache_dir(), "");
  }
  const char* old_xdg = std::getenv("XDG_CACHE_HOME");
  const std::string saved_xdg = old_xdg ? old_xdg : "";
  const char* old_cache = std::getenv("ACCUMCL_CACHE_DIR");
  const std::string saved_cache = old_cache ? old_cache : "";
  ::unsetenv("ACCUMCL_CACHE_DIR");
  ::setenv("XDG_CACHE_HOME", "/x/cache", 1);
  EXPECT_EQ(program_cache_dir(), "/x/cache/accumcl");
  ::unsetenv("XDG_CACHE_HOME");
  if (const char* home = std::getenv("HOME")) {
    EXPECT_EQ(program_cache_dir(), std::string(home) + "/.cache/accumcl");
  }
  if (old_xdg) ::setenv("XDG_CACHE_HOME", saved_xdg.c_str(), 1);
  if (old_cache) ::setenv("ACCUMCL_CACHE_DIR", saved_cache.c_str(), 1);
}

// The stored binary is what runs: the counts say so, and a stored binary of
// another program (out = a x - i, put under this program's key with a right
// checksum) computes that program's values, which a build from source would
// not.
TEST(ProgramCache, StoredBinaryIsUsedAndComputesTheSame) {
  const std::string kdir = kernel_dir();
  ::setenv("ACCUMCL_KERNEL_DIR", kdir.c_str(), 1);
  const std::string dir = testing::temp_dir("program_cache_store");
  CacheDir c(dir);
  const std::vector<float> want = expected_axpi();
  ProgramCacheCounts before = program_cache_counts();
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=1")), want);
  }
  EXPECT_TRUE(counts_are(since(before), 0, 1, 1, 0));
  const auto files = cache_files(dir);
  ASSERT_EQ(files.size(), 1u);
  const auto written = fs::last_write_time(files[0]);
  const auto size = fs::file_size(files[0]);
  // Other options are another key: another file.
  before = program_cache_counts();
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=2")), want);
  }
  EXPECT_TRUE(counts_are(since(before), 0, 1, 1, 0));
  EXPECT_EQ(cache_files(dir).size(), 2u);
  // A fresh device (no program in memory) builds from the stored binary:
  // same results, the file left as it was.
  before = program_cache_counts();
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=1")), want);
  }
  EXPECT_TRUE(counts_are(since(before), 1, 0, 0, 0));
  EXPECT_EQ(fs::last_write_time(files[0]), written);
  EXPECT_EQ(fs::file_size(files[0]), size);

  // The binary of out[i] = a * x[i] - i, built through a cache of its own.
  const std::string other_kdir = testing::temp_dir("program_cache_store_other_kernels");
  std::string other_source = kSource;
  other_source.replace(other_source.find("+ (float)i"), 10, "- (float)i");
  std::ofstream(other_kdir + "/axpi.cl") << other_source;
  const std::string other_dir = testing::temp_dir("program_cache_store_other");
  const std::vector<float> other_want = expected_axpi(true);
  {
    CacheDir o(other_dir);
    ::setenv("ACCUMCL_KERNEL_DIR", other_kdir.c_str(), 1);
    const Device d = Device::open();
    ASSERT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=1")), other_want);
    ::setenv("ACCUMCL_KERNEL_DIR", kdir.c_str(), 1);
  }
  const auto other_files = cache_files(other_dir);
  ASSERT_EQ(other_files.size(), 1u);
  ASSERT_NE(other_files[0].filename(), files[0].filename());
  const std::string swapped =
      entry_with(split_entry(slurp_file(files[0])).head, split_entry(slurp_file(other_files[0])).binary);
  std::ofstream(files[0], std::ios::binary | std::ios::trunc) << swapped;
  before = program_cache_counts();
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=1")), other_want) << "the stored binary did not run";
  }
  EXPECT_TRUE(counts_are(since(before), 1, 0, 0, 0));
  ::unsetenv("ACCUMCL_KERNEL_DIR");
}

// A PoCL binary cut short under a right checksum (every check of the file
// passes) once crashed clCreateProgramWithBinary (SIGSEGV: PoCL follows the
// lengths inside its binary): passed over, built from source, replaced.
TEST(ProgramCache, TruncatedBinaryUnderARightChecksumFallsBackToSource) {
  const std::string kdir = kernel_dir();
  ::setenv("ACCUMCL_KERNEL_DIR", kdir.c_str(), 1);
  const std::string dir = testing::temp_dir("program_cache_truncated");
  CacheDir c(dir);
  const std::vector<float> want = expected_axpi();
  {
    const Device d = Device::open();
    ASSERT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=5")), want);
  }
  const auto files = cache_files(dir);
  ASSERT_EQ(files.size(), 1u);
  const Entry good = split_entry(slurp_file(files[0]));
  ASSERT_GT(good.binary.size(), 1000u);
  for (const std::size_t keep : {good.binary.size() - 1, good.binary.size() * 9 / 10, good.binary.size() / 2,
                                 good.binary.size() / 10, std::size_t(100)}) {
    SCOPED_TRACE("the binary cut to " + std::to_string(keep) + " of " + std::to_string(good.binary.size()) +
                 " bytes");
    std::ofstream(files[0], std::ios::binary | std::ios::trunc) << entry_with(good.head, good.binary.substr(0, keep));
    const ProgramCacheCounts before = program_cache_counts();
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=5")), want);
    EXPECT_TRUE(counts_are(since(before), 0, 1, 1, 1));
    EXPECT_GT(split_entry(slurp_file(files[0])).binary.size(), keep);  // a whole entry again
  }
  ::unsetenv("ACCUMCL_KERNEL_DIR");
}

TEST(ProgramCache, CorruptOrRefusedFilesFallBackToSource) {
  const std::string kdir = kernel_dir();
  ::setenv("ACCUMCL_KERNEL_DIR", kdir.c_str(), 1);
  const std::string dir = testing::temp_dir("program_cache_corrupt");
  CacheDir c(dir);
  const std::vector<float> want = expected_axpi();
  {
    const Device d = Device::open();
    ASSERT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=3")), want);
  }
  const auto files = cache_files(dir);
  ASSERT_EQ(files.size(), 1u);
  std::string good;
  {
    std::ifstream in(files[0], std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // The header is the magic line, the key line and the checksum line.
  const std::size_t head = good.find('\n', good.find('\n', good.find('\n') + 1) + 1) + 1;
  ASSERT_LT(head, good.size());
  std::string flipped = good;
  flipped[head + (good.size() - head) / 2] ^= 0x5a;  // the checksum no longer matches
  // A right checksum of a binary the driver refuses.
  const std::string refused = entry_with(good.substr(0, head - 17), std::string(4096, '\x07'));
  for (const std::string& content : {std::string(), std::string("garbage"), good.substr(0, head + 10), flipped, refused}) {
    SCOPED_TRACE("file of " + std::to_string(content.size()) + " bytes");
    std::ofstream(files[0], std::ios::binary | std::ios::trunc) << content;
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=3")), want);
    // Replaced by a whole entry again (the same magic and key; the driver's
    // binary need not be the same bytes from build to build).
    std::ifstream in(files[0], std::ios::binary);
    const std::string now((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(now.substr(0, head - 17), good.substr(0, head - 17));
    EXPECT_NE(now, content);
    EXPECT_GT(now.size(), head + 1000);
  }
  ::unsetenv("ACCUMCL_KERNEL_DIR");
}

TEST(ProgramCache, UnusableDirectoryOrNoneStillBuilds) {
  const std::string kdir = kernel_dir();
  ::setenv("ACCUMCL_KERNEL_DIR", kdir.c_str(), 1);
  const std::string base = testing::temp_dir("program_cache_unusable");
  std::ofstream(base + "/a_file") << "x";
  fs::create_directories(base + "/read_only");
  fs::permissions(base + "/read_only", fs::perms::owner_read | fs::perms::owner_exec);
  const std::vector<float> want = expected_axpi();
  for (const std::string& dir : {base + "/a_file/below", base + "/read_only", std::string()}) {
    SCOPED_TRACE("ACCUMCL_CACHE_DIR='" + dir + "'");
    CacheDir c(dir);
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=4")), want);
  }
  fs::permissions(base + "/read_only", fs::perms::owner_all);
  // root may write a read-only directory; an empty value writes nothing anywhere.
  EXPECT_TRUE(cache_files(base).empty());
  ::unsetenv("ACCUMCL_KERNEL_DIR");
}

// The command end to end: two runs with a fresh cache give the same output
// bits, and the second builds every program from the binaries the first
// stored (ACCUMCL_CACHE_LOG's note counts them).
TEST(ProgramCache, CommandRunsTheSameFromTheCache) {
  const std::string dir = testing::temp_dir("program_cache_cli");
  const std::string cache = dir + "/cache";
  for (int j = 0; j < 4; ++j) {
    Image img(5, 3, 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 0.01f * static_cast<float>((i * 7 + j * 3) % 90);
    write_image(frame_path(dir + "/in.####.exr", j), img);
  }
  // "N program(s) from stored binaries, M built from source (K stored), P stored file(s) passed over"
  auto counts = [](const std::string& err) {
    std::vector<int> n;
    const auto at = err.find("accumcl: note: program cache '");
    if (at == std::string::npos) return n;
    std::istringstream in(err.substr(err.find("': ", at) + 3));
    std::string word;
    while (in >> word) {
      if (!word.empty() && word.front() == '(') word.erase(0, 1);
      if (!word.empty() && std::isdigit(static_cast<unsigned char>(word.front()))) n.push_back(std::stoi(word));
    }
    return n;
  };
  std::vector<std::vector<float>> outs;
  std::vector<std::vector<int>> logged;
  for (int run = 0; run < 2; ++run) {
    const std::string out = dir + "/o" + std::to_string(run) + ".####.exr";
    const auto r = testing::run_cli("resample --in '" + dir + "/in.####.exr' --in-rate 4 --out '" + out +
                                        "' --out-rate 1 --filter triangle --quiet",
                                    "ACCUMCL_CACHE_DIR='" + cache + "' ACCUMCL_CACHE_LOG=1");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // the note alone
    logged.push_back(counts(r.err));
    ASSERT_EQ(logged.back().size(), 4u) << r.err;
    outs.push_back(read_image(frame_path(out, 0)).pixels);
    if (run == 0) {
      EXPECT_FALSE(cache_files(cache).empty());
    }
  }
  const int programs = logged[0][1];
  EXPECT_GE(programs, 1);
  EXPECT_EQ(logged[0], (std::vector<int>{0, programs, programs, 0}));  // all built and stored
  EXPECT_EQ(logged[1], (std::vector<int>{programs, 0, 0, 0}));         // all from the stored binaries
  EXPECT_EQ(outs[0], outs[1]);
  EXPECT_FALSE(outs[0].empty());
  // Without the variable, no note.
  const auto quiet = testing::run_cli("resample --in '" + dir + "/in.####.exr' --in-rate 4 --out '" + dir +
                                          "/q.####.exr' --out-rate 1 --filter triangle --quiet",
                                      "ACCUMCL_CACHE_DIR='" + cache + "'");
  EXPECT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;
}

// A render whose every stored binary was cut in half under a right checksum
// crashed (SIGSEGV, exit 139) in every run; now it renders the same frame as
// from a fresh cache, replacing the files.
TEST(ProgramCache, RenderSucceedsOverTruncatedBinaries) {
  const std::string dir = testing::temp_dir("program_cache_cli_truncated");
  const std::string cache = dir + "/cache";
  const std::string render = "render '" + std::string(ACCUMCL_SOURCE_DIR) +
                             "/examples/picket_fence.json' --frames 0 --samples 2 --quiet --out '" + dir;
  const std::string env = "ACCUMCL_CACHE_DIR='" + cache + "'";
  const auto first = testing::run_cli(render + "/a.exr'", env);
  ASSERT_EQ(first.status, 0) << first.err;
  const auto files = cache_files(cache);
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    const Entry e = split_entry(slurp_file(f));
    const std::string cut = entry_with(e.head, e.binary.substr(0, e.binary.size() / 2));
    std::ofstream(f, std::ios::binary | std::ios::trunc) << cut;
  }
  const auto r = testing::run_cli(render + "/b.exr'", env);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_image(dir + "/a.exr").pixels, read_image(dir + "/b.exr").pixels);
  for (const fs::path& f : files) EXPECT_EQ(split_entry(slurp_file(f)).checksum.size(), 17u);
  const auto again = testing::run_cli(render + "/c.exr'", env + " ACCUMCL_CACHE_LOG=1");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find(std::to_string(files.size()) + " program(s) from stored binaries, 0 built from source"),
            std::string::npos)
      << again.err;
}

}  // namespace
}  // namespace accumcl

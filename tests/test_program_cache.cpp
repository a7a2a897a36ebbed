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

#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// The expected values, from the definition (float, no contraction).
std::vector<float> expected_axpi() {
  std::vector<float> out(1000);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const volatile float x = 0.001f * static_cast<float>(i * i % 997);
    const volatile float ax = 1.7f * x;
    out[i] = ax + static_cast<float>(i);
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

TEST(ProgramCache, StoredBinaryIsUsedAndComputesTheSame) {
  const std::string kdir = kernel_dir();
  ::setenv("ACCUMCL_KERNEL_DIR", kdir.c_str(), 1);
  const std::string dir = testing::temp_dir("program_cache_store");
  CacheDir c(dir);
  const std::vector<float> want = expected_axpi();
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=1")), want);
  }
  const auto files = cache_files(dir);
  ASSERT_EQ(files.size(), 1u);
  const auto written = fs::last_write_time(files[0]);
  const auto size = fs::file_size(files[0]);
  // Other options are another key: another file.
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=2")), want);
  }
  EXPECT_EQ(cache_files(dir).size(), 2u);
  // A fresh device (no program in memory) builds from the stored binary:
  // same results, the file left as it was.
  {
    const Device d = Device::open();
    EXPECT_EQ(run_axpi(d, d.program({"axpi.cl"}, "-DUNUSED=1")), want);
  }
  EXPECT_EQ(fs::last_write_time(files[0]), written);
  EXPECT_EQ(fs::file_size(files[0]), size);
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
  std::string refused = good.substr(0, head - 17);   // a right checksum of a binary the driver refuses
  {
    std::string junk(4096, '\x07');
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char ch : junk) {
      h ^= ch;
      h *= 1099511628211ull;
    }
    char buf[18];
    std::snprintf(buf, sizeof buf, "%016llx\n", static_cast<unsigned long long>(h));
    refused += buf + junk;
  }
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
// bits, and the second finds the binaries the first stored.
TEST(ProgramCache, CommandRunsTheSameFromTheCache) {
  const std::string dir = testing::temp_dir("program_cache_cli");
  const std::string cache = dir + "/cache";
  for (int j = 0; j < 4; ++j) {
    Image img(5, 3, 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 0.01f * static_cast<float>((i * 7 + j * 3) % 90);
    write_image(frame_path(dir + "/in.####.exr", j), img);
  }
  std::vector<std::vector<float>> outs;
  for (int run = 0; run < 2; ++run) {
    const std::string out = dir + "/o" + std::to_string(run) + ".####.exr";
    const auto r = testing::run_cli("resample --in '" + dir + "/in.####.exr' --in-rate 4 --out '" + out +
                                        "' --out-rate 1 --filter triangle --quiet",
                                    "ACCUMCL_CACHE_DIR='" + cache + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    outs.push_back(read_image(frame_path(out, 0)).pixels);
    if (run == 0) {
      EXPECT_FALSE(cache_files(cache).empty());
    }
  }
  EXPECT_EQ(outs[0], outs[1]);
  EXPECT_FALSE(outs[0].empty());
}

}  // namespace
}  // namespace accumcl

#include "accumcl/device.hpp"
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>

namespace accumcl {
namespace {

using testing::DeviceTest;

TEST(ClErrorName, NamesKnownAndUnknownCodes) {
  EXPECT_EQ(cl_error_name(CL_OUT_OF_RESOURCES), "CL_OUT_OF_RESOURCES");
  EXPECT_EQ(cl_error_name(CL_INVALID_KERNEL_ARGS), "CL_INVALID_KERNEL_ARGS");
  EXPECT_EQ(cl_error_name(-1001), "CL_PLATFORM_NOT_FOUND_KHR");
  EXPECT_EQ(cl_error_name(-12345), "CL_UNKNOWN_ERROR(-12345)");
  try {
    check_cl(CL_MEM_OBJECT_ALLOCATION_FAILURE, "clCreateBuffer");
    FAIL() << "check_cl did not throw";
  } catch (const DeviceError& e) {
    EXPECT_STREQ(e.what(), "clCreateBuffer failed: CL_MEM_OBJECT_ALLOCATION_FAILURE");
  }
}

TEST(ListDevices, FindsAtLeastOneCpuDevice) {
  const auto devices = list_devices();
  ASSERT_FALSE(devices.empty());
  bool cpu = false;
  for (const DeviceInfo& d : devices) {
    EXPECT_FALSE(d.name.empty());
    EXPECT_GT(d.compute_units, 0u);
    EXPECT_GT(d.global_mem, 0u);
    EXPECT_GT(d.max_alloc, 0u);
    EXPECT_LE(d.max_alloc, d.global_mem);
    cpu = cpu || (d.type & CL_DEVICE_TYPE_CPU);
  }
  EXPECT_TRUE(cpu) << "PoCL's CPU device is expected on the test machine";
}

TEST_F(DeviceTest, TrivialKernelBuildsAndRuns) {
  const char* src = R"CLC(
    __kernel void axpy(float a, __global const float* x, __global float* y) {
      size_t i = get_global_id(0);
      y[i] = a * x[i] + y[i];
    })CLC";
  cl::Program program = device().build_source(src);
  cl::Kernel kernel(program, "axpy");
  const int n = 1000;
  std::vector<float> x(n), y(n);
  std::iota(x.begin(), x.end(), 0.0f);
  std::fill(y.begin(), y.end(), 1.0f);
  cl::Buffer bx(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(float), x.data());
  cl::Buffer by(device().context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, n * sizeof(float), y.data());
  kernel.setArg(0, 2.0f);
  kernel.setArg(1, bx);
  kernel.setArg(2, by);
  device().queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n));
  device().queue().enqueueReadBuffer(by, CL_TRUE, 0, n * sizeof(float), y.data());
  for (int i = 0; i < n; ++i) ASSERT_EQ(y[i], 2.0f * i + 1.0f) << "at " << i;
}

TEST_F(DeviceTest, SyntaxErrorRaisesBuildErrorWithCompilerMessage) {
  const char* src = "__kernel void broken(__global float* y) { y[0] = undeclared_name + ; }";
  try {
    device().build_source(src);
    FAIL() << "a kernel with a syntax error built";
  } catch (const BuildError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("build failed"), std::string::npos) << what;
    // The compiler's own diagnostic, naming the offending identifier.
    EXPECT_NE(e.log().find("undeclared_name"), std::string::npos) << e.log();
    EXPECT_NE(e.log().find("error"), std::string::npos) << e.log();
  }
}

// No shipped kernel includes Random123, so the library adds no include path:
// a kernel that wants Philox passes Random123's -I in the build options.
TEST_F(DeviceTest, Random123PhiloxBuildsWithItsIncludePath) {
  const char* src = R"CLC(
    #include <Random123/philox.h>
    __kernel void draw(__global uint* out) {
      philox4x32_ctr_t c = {{1, 2, 3, 4}};
      philox4x32_key_t k = {{5, 6}};
      philox4x32_ctr_t r = philox4x32(c, k);
      for (int i = 0; i < 4; ++i) out[i] = r.v[i];
    })CLC";
  cl::Program program = device().build_source(src, "-I" ACCUMCL_RANDOM123_INCLUDE_DIR);
  cl::Kernel kernel(program, "draw");
  cl::Buffer out(device().context(), CL_MEM_WRITE_ONLY, 4 * sizeof(cl_uint));
  kernel.setArg(0, out);
  device().queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(1));
  std::array<cl_uint, 4> got{};
  device().queue().enqueueReadBuffer(out, CL_TRUE, 0, sizeof got, got.data());
  // Distinct, non-trivial words (the host-side bit-for-bit check lives in the
  // schedule tests, which own the host generator).
  EXPECT_NE(got[0], 1u);
  EXPECT_NE(got[0], got[1]);
}

TEST_F(DeviceTest, ProgramCacheReturnsTheSameProgram) {
  const std::string dir = testing::temp_dir("kernel_dir");
  std::ofstream(dir + "/tiny.cl") << "__kernel void tiny(__global int* p) { p[0] = 42; }\n";
  ::setenv("ACCUMCL_KERNEL_DIR", dir.c_str(), 1);
  EXPECT_NE(kernel_source("tiny.cl").find("tiny"), std::string::npos);
  cl::Program a = device().program({"tiny.cl"}, "-DX=1");
  cl::Program b = device().program({"tiny.cl"}, "-DX=1");
  EXPECT_EQ(a(), b());
  cl::Program c = device().program({"tiny.cl"}, "-DX=2");
  EXPECT_NE(a(), c());
  EXPECT_THROW(kernel_source("does_not_exist.cl"), DeviceError);
  ::unsetenv("ACCUMCL_KERNEL_DIR");
}

TEST(DeviceOpen, BadIndexIsAnInputError) {
  EXPECT_THROW(Device::open(9999), InputError);
}

TEST(DevicesCommand, ListsTheDeviceAndItsProperties) {
  const auto r = testing::run_cli("devices");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("platform:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("compute units"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("global memory"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("max allocation"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fp64"), std::string::npos) << r.out;
}

TEST(DevicesCommand, NoPlatformSaysHowToInstallOneAndExits1) {
  // An ICD loader pointed at an empty vendor directory sees no platform.
  const std::string dir = testing::temp_dir("empty_icd");
  const std::string cmd = "OCL_ICD_VENDORS='" + dir + "' OPENCL_VENDOR_PATH='" + dir + "' '" +
                          std::string(ACCUMCL_CLI_PATH) + "' devices >/dev/null 2>'" + dir +
                          "/err'";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1);
  const std::string err = testing::slurp(dir + "/err");
  EXPECT_NE(err.find("apt-get install pocl-opencl-icd"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

// Issue 12 #12: --device -1 was taken as "not given" while ACCUMCL_DEVICE=-1
// was refused, and `devices` said nothing of ACCUMCL_DEVICE=99. Both take an
// index of 0 or more; one past the last device is refused naming its source,
// and `devices` warns of a bad ACCUMCL_DEVICE (and marks a good one).
TEST(DevicesCommand, DeviceIndexAndEnvironmentAgree) {
  const std::string dir = testing::temp_dir("device_index");
  const std::string scene = dir + "/s.json";
  std::ofstream(scene) << R"({"width": 4, "height": 4, "objects": [{"type": "fence", "period": 2}]})";
  const std::string img = dir + "/a.exr";
  write_image(img, Image(2, 2, 1, 0.5f));
  const std::vector<std::string> commands = {
      "render '" + scene + "' --samples 2 --out '" + dir + "/x.exr'",
      "accum clear:0 accum:1:'" + img + "' return:1:'" + dir + "/y.exr'",
      "resample --in '" + dir + "/none.####.exr' --in-rate 2 --out '" + dir + "/o.####.exr' --out-rate 1 --filter box",
  };
  const std::size_t count = list_devices().size();
  const std::string too_many = std::to_string(count);  // one past the last index
  for (const std::string& c : commands) {
    for (const std::string bad : {"-1", "-0x1", "1e3", "99999999999", "two"}) {
      const auto r = testing::run_cli(c + " --device " + bad);
      EXPECT_EQ(r.status, 2) << c << " --device " << bad << "\n" << r.err;
      EXPECT_EQ(r.err.rfind("accumcl: --device: expected a device index", 0), 0u) << c << bad << "\n" << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
  }
  const auto past = testing::run_cli(commands[0] + " --device " + too_many);
  EXPECT_EQ(past.status, 2) << past.err;
  EXPECT_EQ(past.err, "accumcl: --device " + too_many + ": only " + too_many +
                          " device(s); see `accumcl devices`\n");
  for (const std::string bad : {"-1", "1e3", "99999999999", "two", " 0"}) {
    ::setenv("ACCUMCL_DEVICE", bad.c_str(), 1);
    const auto r = testing::run_cli(commands[0]);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: ACCUMCL_DEVICE: expected a device index", 0), 0u) << bad << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    const auto d = testing::run_cli("devices");
    EXPECT_EQ(d.status, 0) << bad << "\n" << d.err;
    EXPECT_EQ(d.err.rfind("accumcl: warning: ACCUMCL_DEVICE: ", 0), 0u) << bad << "\n" << d.err;
    EXPECT_EQ(std::count(d.err.begin(), d.err.end(), '\n'), 1) << d.err;
  }
  ::setenv("ACCUMCL_DEVICE", too_many.c_str(), 1);
  const auto r = testing::run_cli(commands[0]);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err, "accumcl: ACCUMCL_DEVICE=" + too_many + ": only " + too_many +
                       " device(s); see `accumcl devices`\n");
  const auto d = testing::run_cli("devices");
  EXPECT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(d.err.rfind("accumcl: warning: ACCUMCL_DEVICE=" + too_many + ": only ", 0), 0u) << d.err;
  EXPECT_NE(d.out.find("]* "), std::string::npos) << d.out;  // still marks the default
  // A good index: taken, marked, no warning.
  const std::string last = std::to_string(count - 1);
  ::setenv("ACCUMCL_DEVICE", last.c_str(), 1);
  const auto ok = testing::run_cli(commands[0] + " --quiet");
  EXPECT_EQ(ok.status, 0) << ok.err;
  const auto listed = testing::run_cli("devices");
  EXPECT_EQ(listed.err, "");
  EXPECT_NE(listed.out.find("[" + last + "]* "), std::string::npos) << listed.out;
  ::unsetenv("ACCUMCL_DEVICE");
}

TEST(Cli, UnknownSubcommandExits2) {
  const auto r = testing::run_cli("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
}  // namespace accumcl

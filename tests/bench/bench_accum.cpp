// ACCUM bandwidth of every accumulation format, beside (a) a two-thread C++
// loop doing the same fp32 multiply-add (this machine's practical memory
// limit), (b) Mesa's glAccum(GL_ACCUM) through OSMesa at 1024^2 RGBA and
// (c) two floors for the snorm16/unorm8 kernel at that size (BM_Snorm16Floor).
// Kernels are timed with OpenCL event profiling; GB/s counts the bytes read
// and written per element: colour + accumulator read + accumulator write;
// min_ms is the fastest single iteration (the machine is shared and noisy).
// Run: build/tests/bench/bench_accum (or `make bench`); docs/performance.md.
#include "accumcl/accum_buffer.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#if ACCUMCL_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>
#endif

namespace {

using namespace accumcl;

Device& device() {
  static Device d = Device::open();
  return d;
}

void BM_Accum(benchmark::State& state, AccumFormat format, ColorFormat color) {
  const int side = static_cast<int>(state.range(0));
  const int channels = static_cast<int>(state.range(1));
  AccumConfig cfg;
  cfg.width = cfg.height = side;
  cfg.channels = channels;
  cfg.accum = format;
  cfg.color = color;
  AccumBuffer buffer(device(), cfg);
  buffer.upload_color(Image(side, side, channels, 0.5f));
  buffer.clear(0.0f);
  for (int k = 0; k < 3; ++k) buffer.enqueue_accum(0.25f);  // warm-up: compile each work-group size
  buffer.finish();
  double best = 1e30;
  for (auto _ : state) {
    cl::Event e = buffer.enqueue_accum(0.25f);
    e.wait();
    const auto t0 = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
    const auto t1 = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
    const double t = static_cast<double>(t1 - t0) * 1e-9;
    best = std::min(best, t);
    state.SetIterationTime(t);
  }
  state.counters["min_ms"] = best * 1e3;
  const double elements = static_cast<double>(side) * side * channels;
  const double bytes = elements * (static_cast<double>(color == ColorFormat::Fp32 ? 4 : 1) +
                                   2.0 * static_cast<double>(accum_bytes_per_element(format)));
  state.counters["GB/s"] = benchmark::Counter(bytes / 1e9, benchmark::Counter::kIsIterationInvariantRate);
}

// (a) acc[i] += w * src[i] in fp32 on two threads: the practical memory limit.
void BM_CppLoopFp32(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) * state.range(0) * state.range(1);
  std::vector<float> src(n, 0.5f), acc(n, 0.0f);
  const float w = 0.25f;
  auto work = [&](std::size_t lo, std::size_t hi) {
    float* a = acc.data();
    const float* s = src.data();
    for (std::size_t i = lo; i < hi; ++i) a[i] += w * s[i];
  };
  double best = 1e30;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    std::thread t(work, 0, n / 2);
    work(n / 2, n);
    t.join();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, dt);
    state.SetIterationTime(dt);
    benchmark::DoNotOptimize(acc.data());
  }
  state.counters["min_ms"] = best * 1e3;
  state.counters["GB/s"] = benchmark::Counter(static_cast<double>(n) * 12 / 1e9,
                                              benchmark::Counter::kIsIterationInvariantRate);
}

// Floors for the snorm16/unorm8 kernel, same launch shape (whole range,
// work-groups of 1024, event-profiled): "bytes" moves the same bytes per
// element (1-byte colour read, 2-byte accumulator read and write) with an
// integer add instead of the conversions; "empty" is a kernel that does
// nothing, i.e. the launch and work-group scheduling overhead.
void BM_Snorm16Floor(benchmark::State& state, bool empty) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) * state.range(0) * state.range(1);
  const cl::Program program = device().build_source(R"CL(
    __kernel void bytes(__global short* acc, __global const uchar* col) {
      const size_t i = get_global_id(0);
      acc[i] = (short)(acc[i] + col[i]);
    }
    __kernel void empty(__global short* acc, __global const uchar* col) {}
  )CL");
  cl::Kernel kernel(program, empty ? "empty" : "bytes");
  cl::Buffer acc(device().context(), CL_MEM_READ_WRITE, 2 * n);
  cl::Buffer col(device().context(), CL_MEM_READ_WRITE, n);
  device().queue().enqueueFillBuffer(acc, cl_uchar{0}, 0, 2 * n);
  device().queue().enqueueFillBuffer(col, cl_uchar{128}, 0, n);
  kernel.setArg(0, acc);
  kernel.setArg(1, col);
  const cl::NDRange local = n % 1024 == 0 ? cl::NDRange(1024) : cl::NullRange;
  for (int k = 0; k < 3; ++k) device().queue().enqueueNDRangeKernel(kernel, cl::NullRange, n, local);
  device().queue().finish();
  double best = 1e30;
  for (auto _ : state) {
    cl::Event e;
    device().queue().enqueueNDRangeKernel(kernel, cl::NullRange, n, local, nullptr, &e);
    e.wait();
    const double t = static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                         e.getProfilingInfo<CL_PROFILING_COMMAND_START>()) * 1e-9;
    best = std::min(best, t);
    state.SetIterationTime(t);
  }
  state.counters["min_ms"] = best * 1e3;
  state.counters["GB/s"] = benchmark::Counter(static_cast<double>(n) * 5 / 1e9,
                                              benchmark::Counter::kIsIterationInvariantRate);
}

#if ACCUMCL_HAVE_OSMESA
// (b) Mesa's software glAccum(GL_ACCUM): RGBA8 colour into RGBA_SNORM16.
void BM_MesaGlAccum(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(side) * side * 4, 128);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 16, nullptr);
  if (!ctx || !OSMesaMakeCurrent(ctx, frame.data(), GL_UNSIGNED_BYTE, side, side)) {
    state.SkipWithError("no OSMesa context");
    return;
  }
  GLint bits = 0;
  glGetIntegerv(GL_ACCUM_RED_BITS, &bits);
  if (bits != 16) {
    state.SkipWithError("OSMesa gave no 16-bit accumulation buffer");
    OSMesaDestroyContext(ctx);
    return;
  }
  glClearAccum(0, 0, 0, 0);
  glClear(GL_ACCUM_BUFFER_BIT);
  glAccum(GL_ACCUM, 0.25f);
  glFinish();
  double best = 1e30;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    glAccum(GL_ACCUM, 0.25f);
    glFinish();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, dt);
    state.SetIterationTime(dt);
  }
  state.counters["min_ms"] = best * 1e3;
  OSMesaDestroyContext(ctx);
  const double elements = static_cast<double>(side) * side * 4;
  state.counters["GB/s"] = benchmark::Counter(elements * (1 + 2 * 2) / 1e9,
                                              benchmark::Counter::kIsIterationInvariantRate);
}
#endif

void sizes(benchmark::internal::Benchmark* b) {
  for (int side : {1024, 4096})
    for (int ch : {1, 4}) b->Args({side, ch});
  b->UseManualTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_Accum, fp32, AccumFormat::Fp32, ColorFormat::Fp32)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Accum, fp64, AccumFormat::Fp64, ColorFormat::Fp32)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Accum, fp32c, AccumFormat::Fp32c, ColorFormat::Fp32)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Accum, fp16, AccumFormat::Fp16, ColorFormat::Fp32)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Accum, snorm16, AccumFormat::Snorm16, ColorFormat::Fp32)->Apply(sizes);
// The format Mesa runs: unorm8 colour into snorm16.
BENCHMARK_CAPTURE(BM_Accum, snorm16_unorm8, AccumFormat::Snorm16, ColorFormat::Unorm8)->Apply(sizes);
BENCHMARK(BM_CppLoopFp32)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Snorm16Floor, bytes, false)->Args({1024, 4})->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Snorm16Floor, empty, true)->Args({1024, 4})->UseManualTime()->Unit(benchmark::kMillisecond);
#if ACCUMCL_HAVE_OSMESA
BENCHMARK(BM_MesaGlAccum)->Arg(1024)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_MAIN();

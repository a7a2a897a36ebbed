// accumcl resample against ffmpeg's tmix, end to end, the start-up of a
// two-frame job against a bare OpenImageIO program, decoding alone, and the
// mix alone against a two-thread C++ multiply-add loop, all in this run.
//
//   bench_resample [--dir DIR] [--outputs N] [--size S] [--reps R] [--keep]
//                  [--baseline CLI]   (also time another accumcl binary, e.g. an
//                                      older build, with the default options)
//                  [--sets noise,rendered] [--formats png,exr]
//                  [--no-decode] [--no-mix]   (leave those tables out)
//
// Decoding alone: OpenImageIO, accumcl's decoders, the bare libraries
// (bench_resample_decode_bare) and ffmpeg, per frame (decode_table below).
//
// The work (docs/performance.md, "Resample"): RGB sequences at 480 fps
// resampled to 24 fps (20 input frames per output frame) with the triangle
// filter (radius 1 output frame: 39 non-zero taps per output), from PNG and
// from EXR files on disk to files of the same format:
//  - "noise": S x S generated frames (1024 by default; a gradient, a moving
//    fence, a disc and per-pixel noise, so they compress badly), 20 M + 20
//    frames for N = M + 1 outputs (N = 4 by default: 80 input frames);
//  - "rendered": examples/resample_480fps.json rendered by `accumcl render
//    --filter comb` (80 frames of 1024^2: fence, star, wheel and a polygon),
//    4 outputs.
//   accumcl: accumcl resample --filter triangle --edges clamp (EXR also with
//            --exr-compression none, which is what ffmpeg's EXR encoder writes)
//   ffmpeg:  tmix=frames=39:weights='1 2 .. 20 .. 2 1':enable='eq(mod(n,20),19)',
//            select='eq(mod(n,20),19)' -fps_mode passthrough
// tmix's window trails (test_resample_ffmpeg.cpp explains the alignment), so
// output n = 20k + 19 is accumcl's output k; both write the same outputs.
// Every command runs once to warm up, then R rounds (2 by default) of all of
// them in turn, so that a change of the machine's load falls on all alike;
// min and median wall times and CPU seconds per run are printed, and each
// accumcl row's throughput over ffmpeg's of the same set and format (ffmpeg's
// median wall time over accumcl's). The load average is printed at the start
// and the end.
//
// Start-up: a two-frame job (frames 0 and 1 at 2 fps into one output at
// 1 fps with a box: their mean) against `accumcl --help` (the target: within
// 0.1 s of it) and bench_resample_oiio_floor, a program
// linked against OpenImageIO only that reads the same two frames and writes
// their mean; `accumcl --help` and `accumcl devices` beside them.
//
// The inputs are generated once (the noise frames in about a minute, the
// render in a few) and kept in DIR.
//
// The mix alone: one output frame of 39 taps from decoded frames held in
// memory, through AccumBuffer as resample did it before batching: CLEAR,
// 39 x ACCUM from the frame where it lies (accum_from on a
// CL_MEM_USE_HOST_PTR buffer of floats, or accum_from_unorm8 on the PNG's
// bytes), RETURN, download; as resample did it earlier (39 x (upload_color +
// ACCUM)); the ACCUM kernels alone (OpenCL event time); and the two-thread
// C++ loops acc[i] += w * src_j[i] over the same 39 frames (floats, and bytes
// read as k * (1/255.f)), and over one 4096^2 x 4 buffer as bench_accum
// measures it. Bytes are counted as the loop's three streams: read src, read
// acc, write acc (12 bytes per element and tap from floats, 9 from bytes).
#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/resample.hpp"
#include "accumcl/work_queue.hpp"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <memory>
#include <thread>
#include <type_traits>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using accumcl::Image;

double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

struct Stat {
  double min = 0, median = 0;
};

Stat stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v.front(), v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2])};
}

Stat time_runs(int reps, const std::function<void()>& f, bool warm_up = true) {
  if (warm_up) f();
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const double t0 = now_s();
    f();
    t.push_back(now_s() - t0);
  }
  return stats(t);
}

void run_or_die(const std::string& cmd) {
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "bench_resample: command failed: %s\n", cmd.c_str());
    std::exit(1);
  }
}

// A render-like frame: a gradient, a fence moving 7/20 px per frame, a disc,
// and a little deterministic noise.
Image make_frame(int size, int j) {
  Image img(size, size, 3);
  const double shift = 0.35 * j;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double fx = std::fmod(x + shift, 16.0) < 8.0 ? 1.0 : 0.0;
      const double dx = x - size * 0.5 - 2.0 * j, dy = y - size * 0.5;
      const double disc = dx * dx + dy * dy < size * size / 16.0 ? 1.0 : 0.0;
      std::uint32_t h = static_cast<std::uint32_t>(x * 73856093u ^ y * 19349663u ^ j * 83492791u);
      h ^= h >> 13;
      h *= 0x5bd1e995u;
      h ^= h >> 15;
      const double noise = (h & 1023u) / 1023.0 * 0.03;
      const double base = static_cast<double>(y) / size;
      img.at(x, y, 0) = static_cast<float>(0.2 + 0.5 * fx * (1 - disc) + 0.25 * disc + noise);
      img.at(x, y, 1) = static_cast<float>(0.3 * base + 0.4 * fx + noise);
      img.at(x, y, 2) = static_cast<float>(0.6 * (1 - base) * (1 - fx) + 0.3 * disc + noise);
    }
  return img;
}

double rusage_seconds(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
double cpu_seconds() { return rusage_seconds(RUSAGE_SELF); }
double child_cpu_seconds() { return rusage_seconds(RUSAGE_CHILDREN); }

// Two threads, acc += w_j * src_j for each source in turn.
template <class T>
double cpp_loop_seconds(std::vector<float>& acc, const std::vector<const T*>& srcs,
                        const std::vector<float>& w) {
  const std::size_t n = acc.size();
  auto work = [&](std::size_t lo, std::size_t hi) {
    float* a = acc.data();
    for (std::size_t s = 0; s < srcs.size(); ++s) {
      const T* src = srcs[s];
      const float ws = w[s];
      if constexpr (std::is_same_v<T, float>) {
        for (std::size_t i = lo; i < hi; ++i) a[i] += ws * src[i];
      } else {
        for (std::size_t i = lo; i < hi; ++i) a[i] += ws * (static_cast<float>(src[i]) * (1.0f / 255.0f));
      }
    }
  };
  const double t0 = now_s();
  std::thread t(work, 0, n / 2);
  work(n / 2, n);
  t.join();
  benchmark::DoNotOptimize(acc.data());
  benchmark::ClobberMemory();
  return now_s() - t0;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string shell_quote(const std::string& s) { return "'" + s + "'"; }

struct Options {
  std::string dir = "/tmp/accumcl_bench_resample";
  int outputs = 4;  // M + 1
  int size = 1024;
  int reps = 2;
  bool keep = false, decode_table = true, mix_table = true;
  std::string baseline;
  std::vector<std::string> sets = {"noise", "rendered"}, formats = {"png", "exr"};
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a <= text.size()) {
    const std::size_t b = std::min(text.find(',', a), text.size());
    if (b > a) out.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  return out;
}

// The options; false (and `status` to exit with) for --help or a bad one.
bool parse_options(int argc, char** argv, Options& o, int& status) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--dir") o.dir = next();
    else if (a == "--outputs") o.outputs = std::max(2, std::atoi(next().c_str()));
    else if (a == "--size") o.size = std::max(64, std::atoi(next().c_str()));
    else if (a == "--reps") o.reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--keep") o.keep = true;
    else if (a == "--baseline") o.baseline = next();
    else if (a == "--sets") o.sets = split_list(next());
    else if (a == "--formats") o.formats = split_list(next());
    else if (a == "--no-decode") o.decode_table = false;
    else if (a == "--no-mix") o.mix_table = false;
    else if (a.rfind("--benchmark_", 0) == 0) continue;  // run_benchmarks.sh passes Google Benchmark's flags to every program
    else {
      std::printf("usage: bench_resample [--dir DIR] [--outputs M+1] [--size S] [--reps R] [--keep] "
                  "[--baseline CLI] [--sets noise,rendered] [--formats png,exr] [--no-decode] [--no-mix]\n");
      status = a == "--help" ? 0 : 2;
      return false;
    }
  }
  return true;
}

// What every part shares: the rates' ratio, the triangle's taps and tmix's
// weights, the input frames, the command and whether ffmpeg is there.
struct Job {
  static constexpr int ratio = 20, half = 19, taps = 2 * half + 1;
  static constexpr int rendered_frames = 80;
  int frames = 0;
  std::string weights;
  bool have_ffmpeg = false;
  std::string cli;

  explicit Job(const Options& o)
      : frames(ratio * (o.outputs - 1) + half + 1),
        have_ffmpeg(std::system("command -v ffmpeg >/dev/null 2>&1") == 0),
        cli(shell_quote(ACCUMCL_CLI_PATH)) {
    for (int d = -half; d <= half; ++d) {
      if (!weights.empty()) weights += ' ';
      weights += std::to_string(ratio - std::abs(d));
    }
  }
  // ffmpeg's tmix of the sequence STEM%04d.EXT into OUT, keeping accumcl's outputs.
  std::string tmix(const std::string& stem, const std::string& ext, const std::string& out) const {
    const std::string sel = "eq(mod(n\\," + std::to_string(ratio) + ")\\," + std::to_string(half) + ")";
    return "ffmpeg -nostdin -v error -y -framerate 480 -start_number 0 -i '" + stem + "%04d." + ext +
           "' -vf \"tmix=frames=" + std::to_string(taps) + ":weights='" + weights + "':enable='" + sel +
           "',select='" + sel + "'\" -fps_mode passthrough -start_number 0 '" + out + "'";
  }
};

// The noise sequences, written on two threads and kept between runs (same
// size), and the rendered ones: examples/resample_480fps.json (80 frames of
// 1024^2 at 480 fps: fence, star, wheel, polygon), each frame a still.
void prepare_inputs(const Options& o, const Job& job) {
  const std::string& dir = o.dir;
  const double g0 = now_s();
  auto generate = [&](int j) {
    const std::string png = accumcl::frame_path(dir + "/in.####.png", j);
    const std::string exr = accumcl::frame_path(dir + "/in.####.exr", j);
    if (fs::exists(png) && fs::exists(exr) && accumcl::read_image_spec(png).width == o.size) return;
    const Image img = make_frame(o.size, j);
    accumcl::write_image(png, img);
    accumcl::write_image(exr, img);
  };
  for (int j = job.frames; fs::exists(accumcl::frame_path(dir + "/in.####.png", j)); ++j) {
    fs::remove(accumcl::frame_path(dir + "/in.####.png", j));  // left by a longer run
    fs::remove(accumcl::frame_path(dir + "/in.####.exr", j));
  }
  if (std::find(o.sets.begin(), o.sets.end(), "noise") != o.sets.end()) {
    accumcl::WorkQueue<void> writes(2, 4);  // a failed write comes back here
    for (int j = 0; j < job.frames; ++j) {
      if (writes.full()) writes.next();
      writes.submit([&generate, j] { generate(j); });
    }
    writes.finish();
  }
  for (const std::string ext : {"png", "exr"}) {
    const std::string pattern = dir + "/r.####." + ext;
    if (fs::exists(accumcl::frame_path(pattern, Job::rendered_frames - 1))) continue;
    run_or_die(job.cli + " render " + shell_quote(std::string(ACCUMCL_SOURCE_DIR) + "/examples/resample_480fps.json") +
               " --filter comb --quiet --out " + shell_quote(pattern));
  }
  std::uintmax_t rendered_bytes = 0;
  for (int j = 0; j < Job::rendered_frames; ++j)
    rendered_bytes += fs::file_size(accumcl::frame_path(dir + "/r.####.png", j));
  std::printf("  inputs ready in %.1f s (rendered PNG frames %.0f kB each on average)\n\n", now_s() - g0,
              rendered_bytes / 1e3 / Job::rendered_frames);
}

struct Row {
  std::string what, set, ext, tool;  // tool: "accumcl", "ffmpeg", "baseline", "variant"
  std::string cmd;
  std::vector<double> wall;
  double cpu = 0;  // CPU seconds per run (user + system, all threads), summed here
  int runs = 0;
  Row(std::string w, std::string s, std::string e, std::string t, std::string c)
      : what(std::move(w)), set(std::move(s)), ext(std::move(e)), tool(std::move(t)), cmd(std::move(c)) {}
};

std::string stem_of(const std::string& set) { return set == "rendered" ? "/r." : "/in."; }

std::vector<Row> end_to_end_rows(const Options& o, const Job& job) {
  std::vector<Row> e2e;
  for (const std::string& set : o.sets)
    for (const std::string& ext : o.formats) {
      const std::string in = o.dir + stem_of(set) + "####." + ext;
      const std::string tag = set + " " + ext;
      const std::string args = " resample --in '" + in + "' --in-rate 480 --out '" + o.dir + "/ac.####." + ext +
                               "' --out-rate 24 --filter triangle --edges clamp --quiet";
      if (!o.baseline.empty())
        e2e.emplace_back("baseline accumcl (" + o.baseline + "), " + tag, set, ext, "baseline",
                         shell_quote(o.baseline) + args);
      e2e.emplace_back("accumcl resample, " + tag, set, ext, "accumcl", job.cli + args);
      if (ext == "exr")
        e2e.emplace_back("accumcl resample --exr-compression none (as ffmpeg writes), " + tag, set, ext, "variant",
                         job.cli + args + " --exr-compression none");
      if (job.have_ffmpeg)
        e2e.emplace_back("ffmpeg tmix, " + tag, set, ext, "ffmpeg",
                         job.tmix(o.dir + stem_of(set), ext, o.dir + "/ff.%04d." + ext));
    }
  return e2e;
}

// The two-frame job: frames 0 and 1 at 2 fps into 1 fps with a box of one
// output frame (output 0 = their mean), against the floor every
// OpenImageIO program pays (a program linked against OpenImageIO only that
// reads the same two frames and writes their mean) and `accumcl --help`.
std::vector<Row> startup_rows(const Options& o, const Job& job) {
  std::vector<Row> startup;
  const std::string in = o.dir + "/r.####.png";
  startup.emplace_back("accumcl resample, two frames (PNG) into one", "", "", "accumcl",
                       job.cli + " resample --in '" + in + "' --in-frames 0-1 --in-rate 2 --out '" + o.dir +
                           "/two.####.png' --out-rate 1 --filter box:width=1 --quiet");
  startup.emplace_back("bare OpenImageIO program: read the same two frames, write their mean", "", "", "floor",
                       shell_quote(ACCUMCL_OIIO_FLOOR_PATH) + " " + shell_quote(accumcl::frame_path(in, 0)) + " " +
                           shell_quote(accumcl::frame_path(in, 1)) + " " + shell_quote(o.dir + "/floor.png"));
  startup.emplace_back("accumcl --help", "", "", "help", job.cli + " --help >/dev/null");
  startup.emplace_back("accumcl devices (PoCL's platform and device discovery)", "", "", "devices",
                       job.cli + " devices >/dev/null");
  return startup;
}

// Each command once to warm up, then `rounds` rounds of every command in
// turn, so that a change of load hits all of them alike.
void run_rounds(std::vector<Row>& rows, int rounds) {
  for (Row& r : rows) run_or_die(r.cmd);
  for (int k = 0; k < rounds; ++k)
    for (Row& r : rows) {
      const double k0 = child_cpu_seconds();
      const double t0 = now_s();
      run_or_die(r.cmd);
      r.wall.push_back(now_s() - t0);
      r.cpu += child_cpu_seconds() - k0;
      ++r.runs;
    }
}

// Same answer: every 8-bit value within 1 of ffmpeg's (a check, not a
// timing), on the PNG sets.
void check_against_ffmpeg(const Options& o, const Job& job) {
  if (!job.have_ffmpeg || std::find(o.formats.begin(), o.formats.end(), "png") == o.formats.end()) return;
  for (const std::string& set : o.sets) {
    const std::string ac = o.dir + "/ac.####.png", ff = o.dir + "/ff.%04d.png";
    run_or_die(job.cli + " resample --in '" + o.dir + stem_of(set) + "####.png' --in-rate 480 --out '" + ac +
               "' --out-rate 24 --filter triangle --edges clamp --quiet");
    run_or_die(job.tmix(o.dir + stem_of(set), "png", ff));
    const Image a = accumcl::read_image(accumcl::frame_path(ac, 1));
    const Image b = accumcl::read_image(accumcl::frame_path(ff, 1));
    float worst = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) worst = std::max(worst, std::abs(a.pixels[i] - b.pixels[i]));
    std::printf("  check (%s): output 1, accumcl vs ffmpeg, max |difference| = %.0f/255\n", set.c_str(),
                worst * 255.0f);
  }
}

void print_end_to_end(const Options& o, const std::vector<Row>& e2e) {
  std::printf("\n| end to end (%d outputs), whole process | min s | median s | CPU s per run |\n"
              "| --- | --- | --- | --- |\n", o.outputs);
  for (const Row& r : e2e) {
    const Stat st = stats(r.wall);
    std::printf("| %s | %.2f | %.2f | %.2f |\n", r.what.c_str(), st.min, st.median, r.cpu / r.runs);
  }
  // Each accumcl row against the ffmpeg row of its set and format: the ratio
  // of ffmpeg's median wall time to accumcl's (accumcl's throughput over ffmpeg's).
  std::printf("\n| throughput / ffmpeg tmix's, same run | median | min | CPU, ffmpeg / accumcl | target |\n"
              "| --- | --- | --- | --- | --- |\n");
  for (const Row& a : e2e) {
    if (a.tool == "ffmpeg") continue;
    for (const Row& f : e2e)
      if (f.tool == "ffmpeg" && f.set == a.set && f.ext == a.ext)
        std::printf("| %s | %.2fx | %.2fx | %.2f | %s |\n", a.what.c_str(), stats(f.wall).median / stats(a.wall).median,
                    stats(f.wall).min / stats(a.wall).min, (f.cpu / f.runs) / (a.cpu / a.runs),
                    a.set == "rendered" ? (a.ext == "png" ? ">= 1.2x" : ">= 1.0x") : ">= 1x");
  }
}

void print_startup(const std::vector<Row>& startup) {
  std::printf("\n| start-up, whole process | min s | median s | CPU s per run |\n| --- | --- | --- | --- |\n");
  for (const Row& r : startup) {
    const Stat st = stats(r.wall);
    std::printf("| %s | %.3f | %.3f | %.3f |\n", r.what.c_str(), st.min, st.median, r.cpu / r.runs);
  }
  std::printf("| two-frame resample minus the OpenImageIO floor | %.3f | %.3f | |\n",
              stats(startup[0].wall).min - stats(startup[1].wall).min,
              stats(startup[0].wall).median - stats(startup[1].wall).median);
  std::printf("| two-frame resample minus `accumcl --help` (target <= 0.1 s) | %.3f | %.3f | %.3f |\n",
              stats(startup[0].wall).min - stats(startup[2].wall).min,
              stats(startup[0].wall).median - stats(startup[2].wall).median,
              startup[0].cpu / startup[0].runs - startup[2].cpu / startup[2].runs);
  std::printf("load average at the end: %s\n", load_average().c_str());
}

// Decoding alone, per frame, over all the input files: OpenImageIO (as
// resample read before issue 30) and accumcl's own decoders (read_image_into:
// PNG through libdeflate and its own unfiltering or libspng, EXR's ZIP
// scanlines through libdeflate), each in one thread into one reused buffer;
// the libraries bare (bench_resample_decode_bare, linked against libspng and
// OpenEXR only: spng_decode_image, and Imf::InputFile with 0 and 2 pool
// threads); and ffmpeg's own decoders (-f null, one thread and its default
// threading, whole process).
void decode_table(const Options& o, const Job& job) {
  struct DecodeRow {
    std::string what;
    Stat s;          // wall, per frame
    double cpu = 0;  // CPU time per frame, all threads (children for ffmpeg)
  };
  std::vector<DecodeRow> decode;
  const int reps = o.reps;
  for (const std::string& set : o.sets)
    for (const std::string& ext : o.formats) {
      const std::string stem = stem_of(set);
      const int n = set == "rendered" ? Job::rendered_frames : job.frames;
      const std::string tag = set + " " + ext;
      std::vector<float> buf(static_cast<std::size_t>(o.size) * o.size * 4);
      for (const accumcl::ImageDecoder via : {accumcl::ImageDecoder::OpenImageIO, accumcl::ImageDecoder::Fastest}) {
        const auto read_all = [&] {
          for (int j = 0; j < n; ++j)
            accumcl::read_image_into(
                accumcl::frame_path(o.dir + stem + "####." + ext, j),
                [&](const accumcl::ImageSpec&, std::size_t) { return static_cast<void*>(buf.data()); }, via);
        };
        // Wall time with OpenImageIO's own threads as they are by default (its
        // EXR reader uses them), and the process's CPU time (all threads) per frame.
        const double c0 = cpu_seconds();
        const Stat t = time_runs(reps, read_all);
        const double cpu = (cpu_seconds() - c0) / ((reps + 1) * n);
        decode.push_back({std::string(via == accumcl::ImageDecoder::OpenImageIO
                                          ? "OpenImageIO (read_image_into before issue 30), one caller, "
                                          : "accumcl's decoder (read_image_into), one caller, ") +
                              tag,
                          {t.min / n, t.median / n},
                          cpu});
      }
      std::string files;
      for (int j = 0; j < n; ++j) files += " " + shell_quote(accumcl::frame_path(o.dir + stem + "####." + ext, j));
      for (const int threads : ext == "png" ? std::vector<int>{0} : std::vector<int>{0, 2}) {
        const std::string out = o.dir + "/decode_bare.txt";
        run_or_die(shell_quote(ACCUMCL_DECODE_BARE_PATH) + " " + ext + " " + std::to_string(threads) + " " +
                   std::to_string(reps) + files + " > " + shell_quote(out));
        double mn = 0, med = 0, cpu = 0;
        std::ifstream(out) >> mn >> med >> cpu;
        decode.push_back({(ext == "png" ? std::string("bare libspng (spng_decode_image), ")
                                        : "bare OpenEXR (Imf::InputFile, " + std::to_string(threads) + " pool threads), ") +
                              tag,
                          {mn / 1e3, med / 1e3},
                          cpu / 1e3});
      }
      if (job.have_ffmpeg) {
        const std::string ff = "ffmpeg -nostdin -v error -framerate 480 -start_number 0 -i '" + o.dir + stem + "%04d." +
                               ext + "' -f null -";
        double k0 = child_cpu_seconds();
        const Stat one = time_runs(reps, [&] { run_or_die("ffmpeg -threads 1" + ff.substr(6)); });
        decode.push_back({"ffmpeg -threads 1 ... -f null (whole process), " + tag, {one.min / n, one.median / n},
                          (child_cpu_seconds() - k0) / ((reps + 1) * n)});
        k0 = child_cpu_seconds();
        const Stat any = time_runs(reps, [&] { run_or_die(ff); });
        decode.push_back({"ffmpeg ... -f null, its default threads (whole process), " + tag,
                          {any.min / n, any.median / n}, (child_cpu_seconds() - k0) / ((reps + 1) * n)});
      }
    }
  if (decode.empty()) return;
  std::printf("\n| decoding alone | wall ms per frame, min | median | CPU ms per frame (all threads) |\n"
              "| --- | --- | --- | --- |\n");
  for (const DecodeRow& r : decode)
    std::printf("| %s | %.1f | %.1f | %.1f |\n", r.what.c_str(), 1e3 * r.s.min, 1e3 * r.s.median, 1e3 * r.cpu);
}

// The 39 frames of one output as resample holds them: page-aligned host
// memory wrapped in CL_MEM_USE_HOST_PTR buffers, floats (from the EXR files)
// and bytes (from the PNG files, read_image_into); and the taps' weights.
struct MixFrames {
  struct Aligned {
    void* p = nullptr;
    explicit Aligned(std::size_t bytes) : p(std::aligned_alloc(4096, (bytes + 4095) / 4096 * 4096)) {}
    ~Aligned() { std::free(p); }
  };
  std::vector<Image> src;
  std::size_t elems = 0;
  std::vector<std::unique_ptr<Aligned>> host_f, host_u8;
  std::vector<cl::Buffer> dev_f, dev_u8;
  std::vector<float> w;

  MixFrames(const accumcl::Device& device, const std::string& dir) {
    const int taps = Job::taps, half = Job::half, ratio = Job::ratio;
    for (int j = 0; j < taps; ++j)
      src.push_back(accumcl::read_image(accumcl::frame_path(dir + "/in.####.exr", ratio + j - half)));
    elems = src[0].pixels.size();
    for (int j = 0; j < taps; ++j) {
      host_f.push_back(std::make_unique<Aligned>(elems * 4));
      std::memcpy(host_f.back()->p, src[j].pixels.data(), elems * 4);
      dev_f.emplace_back(device.context(), CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, elems * 4, host_f.back()->p);
      host_u8.push_back(std::make_unique<Aligned>(elems));
      accumcl::read_image_into(accumcl::frame_path(dir + "/in.####.png", ratio + j - half),
                               [&](const accumcl::ImageSpec&, std::size_t) { return host_u8.back()->p; });
      dev_u8.emplace_back(device.context(), CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, elems, host_u8.back()->p);
    }
    double wsum = 0;
    for (int d = -half; d <= half; ++d) wsum += ratio - std::abs(d);
    for (int d = -half; d <= half; ++d) w.push_back(static_cast<float>((ratio - std::abs(d)) / wsum));
  }
};

struct MixTimes {
  Stat mix_f, mix_u8, many_f, many_u8, mix_old, upload, kernel;
};

// The mix through AccumBuffer: as resample mixes now (up to 8 taps per
// launch), one launch per tap, as it mixed before (upload + ACCUM), the
// uploads alone and the ACCUM kernels alone (OpenCL event time).
MixTimes time_device_mix(const accumcl::Device& device, const MixFrames& m, int size, int reps) {
  const int taps = Job::taps;
  accumcl::AccumConfig cfg;
  cfg.width = size;
  cfg.height = size;
  cfg.channels = 3;
  accumcl::AccumBuffer acc(device, cfg);
  Image result;
  MixTimes t;
  const auto one_per_tap = [&](const std::vector<cl::Buffer>& frames_dev, bool unorm8) {
    return time_runs(reps + 2, [&] {
      acc.clear(0.0f);
      for (int j = 0; j < taps; ++j) {
        if (unorm8) acc.accum_from_unorm8(frames_dev[j], m.w[j]);
        else acc.accum_from(frames_dev[j], m.w[j]);
      }
      acc.ret(1.0f);
      result = acc.download_color();
    });
  };
  t.mix_f = one_per_tap(m.dev_f, false);
  t.mix_u8 = one_per_tap(m.dev_u8, true);
  const auto mix_many = [&](const std::vector<cl::Buffer>& frames_dev, bool unorm8) {
    return time_runs(reps + 2, [&] {
      acc.clear(0.0f);
      for (int j = 0; j < taps; j += 8) {
        const int n = std::min(8, taps - j);
        const cl::Buffer* p[8];
        for (int k = 0; k < n; ++k) p[k] = &frames_dev[j + k];
        acc.accum_from_many(p, m.w.data() + j, n, unorm8);
      }
      acc.ret(1.0f);
      result = acc.download_color();
    });
  };
  t.many_f = mix_many(m.dev_f, false);
  t.many_u8 = mix_many(m.dev_u8, true);
  t.mix_old = time_runs(reps + 2, [&] {
    acc.clear(0.0f);
    for (int j = 0; j < taps; ++j) {
      acc.upload_color(m.src[j]);
      acc.accum(m.w[j]);
    }
    acc.ret(1.0f);
    result = acc.download_color();
  });
  t.upload = time_runs(reps + 2, [&] {
    for (int j = 0; j < taps; ++j) acc.upload_color(m.src[j]);
    acc.finish();
  });
  acc.upload_color(m.src[Job::half]);
  std::vector<double> kernel_t;
  for (int r = 0; r < reps + 3; ++r) {
    double total = 0;
    for (int j = 0; j < taps; ++j) {
      cl::Event e = acc.enqueue_accum(m.w[j]);
      e.wait();
      total += 1e-9 * static_cast<double>(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                                          e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
    }
    if (r > 0) kernel_t.push_back(total);
  }
  t.kernel = stats(kernel_t);
  return t;
}

// The mix alone, on the device and in the two-thread C++ loops beside it.
void mix_table(const Options& o) {
  const int taps = Job::taps, reps = o.reps;
  const accumcl::Device device = accumcl::Device::open();
  const MixFrames m(device, o.dir);
  const MixTimes t = time_device_mix(device, m, o.size, reps);
  std::vector<const float*> ptrs;
  for (const Image& s : m.src) ptrs.push_back(s.pixels.data());
  std::vector<const std::uint8_t*> ptrs_u8;
  for (const auto& h : m.host_u8) ptrs_u8.push_back(static_cast<const std::uint8_t*>(h->p));
  std::vector<float> host_acc(m.elems, 0.0f);
  std::vector<double> loop_t, loop_u8_t;
  for (int r = 0; r < reps + 3; ++r) {
    const double lt = cpp_loop_seconds(host_acc, ptrs, m.w);
    if (r > 0) loop_t.push_back(lt);
    const double t8 = cpp_loop_seconds(host_acc, ptrs_u8, m.w);
    if (r > 0) loop_u8_t.push_back(t8);
  }
  const Stat loop = stats(loop_t), loop_u8 = stats(loop_u8_t);
  std::vector<float> big_src(std::size_t{4096} * 4096 * 4, 0.5f), big_acc(big_src.size(), 0.0f);
  std::vector<double> big_t;
  for (int r = 0; r < reps + 3; ++r) {
    const double bt = cpp_loop_seconds(big_acc, std::vector<const float*>{big_src.data()}, {0.25f});
    if (r > 0) big_t.push_back(bt);
  }
  const Stat big = stats(big_t);

  const double bytes_f = static_cast<double>(m.elems) * 12.0 * taps;  // per output frame
  const double bytes_u8 = static_cast<double>(m.elems) * 9.0 * taps;
  auto gbs = [](double bytes, double s) { return bytes / s / 1e9; };
  const double loop_gbs = gbs(bytes_f, loop.min);
  const double loop_u8_gbs = gbs(bytes_u8, loop_u8.min);
  const double big_gbs = gbs(static_cast<double>(big_src.size()) * 12.0, big.min);
  std::printf("\n| mix of one output frame (%d taps; bytes counted per element and tap: 12 from floats, 9 from bytes) "
              "| min ms | median ms | GB/s (min) | of the C++ loop, same frames and source type | of the C++ loop, 4096^2x4 |\n"
              "| --- | --- | --- | --- | --- | --- |\n",
              taps);
  auto row = [&](const char* what, const Stat& s, double bytes, double ref_gbs) {
    std::printf("| %s | %.1f | %.1f | %.1f | %.0f%% | %.0f%% |\n", what, 1e3 * s.min, 1e3 * s.median,
                gbs(bytes, s.min), 100.0 * gbs(bytes, s.min) / ref_gbs, 100.0 * gbs(bytes, s.min) / big_gbs);
  };
  row("resample's mix now, float frames: CLEAR, 5 x accum_from_many (8 taps a launch), RETURN, download", t.many_f,
      bytes_f, loop_gbs);
  row("resample's mix now, 8-bit frames: CLEAR, 5 x accum_from_many (8 taps a launch), RETURN, download", t.many_u8,
      bytes_u8, loop_u8_gbs);
  row("one launch per tap, float frames: CLEAR, 39 x accum_from, RETURN, download", t.mix_f, bytes_f, loop_gbs);
  row("one launch per tap, 8-bit frames: CLEAR, 39 x accum_from_unorm8, RETURN, download", t.mix_u8, bytes_u8,
      loop_u8_gbs);
  row("before: CLEAR, 39 x (upload_color + ACCUM), RETURN, download", t.mix_old, bytes_f, loop_gbs);
  row("ACCUM kernels alone (event time; one colour buffer, cache-resident)", t.kernel, bytes_f, loop_gbs);
  row("uploads alone (upload_color: clEnqueueWriteBuffer)", t.upload, bytes_f, loop_gbs);
  row("two-thread C++ loop, same 39 float frames", loop, bytes_f, loop_gbs);
  row("two-thread C++ loop, same 39 8-bit frames (k * (1/255.f))", loop_u8, bytes_u8, loop_u8_gbs);
  std::printf("| two-thread C++ loop, one 4096^2x4 buffer (bench_accum's) | %.1f | %.1f | %.1f | | 100%% |\n",
              1e3 * big.min, 1e3 * big.median, big_gbs);
}

void remove_outputs(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("ac.", 0) == 0 || n.rfind("ff.", 0) == 0) fs::remove(e.path());
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  int status = 0;
  if (!parse_options(argc, argv, o, status)) return status;
  fs::create_directories(o.dir);
  const Job job(o);
  std::printf("bench_resample: %dx%d RGB, %d input frames at 480 fps -> %d output frames at 24 fps, "
              "triangle (%d taps), %d runs of each command in turn after a warm-up, files in %s\n"
              "load average at the start: %s (%u hardware threads)\n",
              o.size, o.size, job.frames, o.outputs, Job::taps, o.reps, o.dir.c_str(), load_average().c_str(),
              std::thread::hardware_concurrency());
  prepare_inputs(o, job);
  std::vector<Row> e2e = end_to_end_rows(o, job), startup = startup_rows(o, job);
  run_rounds(e2e, o.reps);
  run_rounds(startup, std::max(o.reps, 5));
  check_against_ffmpeg(o, job);
  print_end_to_end(o, e2e);
  print_startup(startup);
  if (o.decode_table) decode_table(o, job);
  if (o.mix_table) mix_table(o);
  if (!o.keep) remove_outputs(o.dir);
  return 0;
}

// What each output encoding costs (docs/performance.md, "Writing frames"):
// every EXR compression (float channels, and half channels for an 8-bit
// frame) and every PNG zlib level, on the frames given, encoded into memory
// by encode_image as `accumcl render` does it (OpenEXR with its own threads
// for the chunks), one frame at a time.
//
//   bench_frame_output [--reps R] FRAME.exr ...
//
// Each FRAME.exr is read (float; a frame whose values are all k/255, as a
// --color unorm8 render gives, is also encoded with --exr-half), then each
// setting is encoded once to warm up and R times (5 by default; 2 for one
// that takes over a second); the table
// gives the minimum and median wall time, the CPU time of the median run
// (every thread of the process: OpenEXR's too) and the bytes, as a
// Markdown table on stdout. tests/bench/frame_output.sh renders the frames
// and runs this beside the end-to-end renders.
#include "accumcl/image_io.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using accumcl::Image;
using accumcl::WriteOptions;

double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

bool all_8bit(const Image& img) {
  for (float v : img.pixels)
    if (v != static_cast<float>(accumcl::quantize_unorm8(v)) * (1.0f / 255.0f)) return false;
  return true;
}

struct Setting {
  std::string name, ext;
  WriteOptions options;
};

std::vector<Setting> settings(bool eight) {
  std::vector<Setting> s;
  for (const char* c : {"none", "rle", "zips", "zip", "piz"}) {
    Setting e{std::string("exr ") + c, ".exr", {}};
    e.options.exr_compression = c;
    s.push_back(e);
    if (eight) {
      e.name += " --exr-half";
      e.options.exr_half = true;
      s.push_back(e);
    }
  }
  for (int level = 0; level <= 9; ++level) {
    Setting p{"png --png-level " + std::to_string(level), ".png", {}};
    p.options.png_level = level;
    s.push_back(p);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 5;
  std::vector<std::string> frames;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else frames.push_back(a);
  }
  if (frames.empty()) {
    std::fprintf(stderr, "usage: bench_frame_output [--reps R] FRAME.exr ...\n");
    return 2;
  }
  std::printf("| frame | output | wall ms (min) | wall ms (median) | CPU ms | bytes | of raw |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  for (const std::string& path : frames) {
    const Image img = accumcl::read_image(path);
    const bool eight = all_8bit(img);
    const std::string label = std::filesystem::path(path).stem().string() + " (" + std::to_string(img.width) + "x" +
                              std::to_string(img.height) + "x" + std::to_string(img.channels) +
                              (eight ? ", 8-bit values" : "") + ")";
    for (const Setting& s : settings(eight)) {
      const std::string name = "frame" + s.ext;  // picks the format; nothing is written
      const auto w0 = std::chrono::steady_clock::now();
      std::size_t bytes = accumcl::encode_image(name, img, s.options).bytes.size();  // warm-up
      // A setting that takes over a second (PNG's top levels) runs twice.
      const int n = std::chrono::steady_clock::now() - w0 > std::chrono::seconds(1) ? std::min(reps, 2) : reps;
      std::vector<std::pair<double, double>> runs;  // wall, CPU
      for (int r = 0; r < n; ++r) {
        const double c0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        bytes = accumcl::encode_image(name, img, s.options).bytes.size();
        runs.push_back({std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                        cpu_seconds() - c0});
      }
      std::sort(runs.begin(), runs.end());
      const double raw = static_cast<double>(img.pixels.size()) * (s.ext == ".png" ? 1 : 4);
      std::printf("| %s | %s | %.1f | %.1f | %.0f | %zu | %.1f%% |\n", label.c_str(), s.name.c_str(),
                  runs.front().first * 1e3, runs[runs.size() / 2].first * 1e3, runs[runs.size() / 2].second * 1e3,
                  bytes, 100.0 * static_cast<double>(bytes) / raw);
      std::fflush(stdout);
    }
  }
  return 0;
}

// The decoders alone, for bench_resample's decode table: a program linked
// against libspng and OpenEXR only (no OpenImageIO, no OpenCL, no accumcl)
// that decodes the files it is given one after the other in one thread, as
// a bare program of each library would: PNG with spng_decode_image into the
// file's own format, EXR with Imf::InputFile into interleaved floats through
// OpenEXR's pool of THREADS threads (0: the calling thread only). Each file
// is read into memory first (not timed for PNG, as for EXR the file is the
// library's to read). Prints the wall and CPU (all threads) milliseconds per
// frame, after one warm-up pass over all files.
//
//   bench_resample_decode_bare png|exr THREADS REPS FILE...
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfThreading.h>
#include <spng.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<unsigned char> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool decode_png(const std::vector<unsigned char>& file, std::vector<unsigned char>& out) {
  spng_ctx* ctx = spng_ctx_new(0);
  std::size_t len = 0;
  bool ok = ctx && spng_set_png_buffer(ctx, file.data(), file.size()) == 0 &&
            spng_decoded_image_size(ctx, SPNG_FMT_PNG, &len) == 0;
  if (ok) {
    out.resize(len);
    ok = spng_decode_image(ctx, out.data(), len, SPNG_FMT_PNG, 0) == 0;
  }
  spng_ctx_free(ctx);
  return ok;
}

void decode_exr(const std::string& path, std::vector<float>& out) {
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  const std::size_t w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  std::vector<std::string> names;
  for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it)
    names.emplace_back(it.name());
  std::reverse(names.begin(), names.end());  // B, G, R -> R, G, B (A first, left as it is)
  const std::size_t c = names.size();
  out.resize(w * h * c);
  Imf::FrameBuffer fb;
  for (std::size_t k = 0; k < c; ++k)
    fb.insert(names[k], Imf::Slice::Make(Imf::FLOAT, out.data() + k, dw, c * sizeof(float), c * sizeof(float) * w));
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: bench_resample_decode_bare png|exr THREADS REPS FILE...\n");
    return 2;
  }
  const std::string kind = argv[1];
  const int threads = std::atoi(argv[2]), reps = std::max(1, std::atoi(argv[3]));
  const std::vector<std::string> files(argv + 4, argv + argc);
  Imf::setGlobalThreadCount(threads);
  std::vector<std::vector<unsigned char>> bytes;
  if (kind == "png")
    for (const std::string& f : files) bytes.push_back(slurp(f));
  std::vector<unsigned char> px;
  std::vector<float> fx;
  std::vector<double> wall;
  double cpu = 0;
  for (int r = 0; r <= reps; ++r) {
    const double c0 = cpu_seconds(), t0 = now_s();
    for (std::size_t i = 0; i < files.size(); ++i) {
      if (kind == "png") {
        if (!decode_png(bytes[i], px)) {
          std::fprintf(stderr, "bench_resample_decode_bare: %s: libspng refuses it\n", files[i].c_str());
          return 1;
        }
      } else {
        try {
          decode_exr(files[i], fx);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "bench_resample_decode_bare: %s: %s\n", files[i].c_str(), e.what());
          return 1;
        }
      }
    }
    if (r == 0) continue;  // the warm-up
    wall.push_back((now_s() - t0) / files.size());
    cpu += (cpu_seconds() - c0) / files.size();
  }
  std::sort(wall.begin(), wall.end());
  std::printf("%.2f %.2f %.2f\n", 1e3 * wall.front(), 1e3 * wall[wall.size() / 2], 1e3 * cpu / reps);
  return 0;
}

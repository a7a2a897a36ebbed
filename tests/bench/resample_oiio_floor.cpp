// The start-up floor of any OpenImageIO program, for bench_resample's
// two-frame job: a program linked against OpenImageIO only (no OpenCL, no
// accumcl) that does that job's work by itself: it reads the two input frames
// and writes their mean, through OpenImageIO as accumcl does.
//
//   bench_resample_oiio_floor IN0 IN1 OUT
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: bench_resample_oiio_floor IN0 IN1 OUT\n");
    return 2;
  }
  OIIO::ImageBuf a(argv[1]), b(argv[2]);
  OIIO::ImageBuf sum = OIIO::ImageBufAlgo::add(a, b);
  OIIO::ImageBuf mean = OIIO::ImageBufAlgo::mul(sum, 0.5f);
  if (mean.has_error() || !mean.write(argv[3])) {
    std::fprintf(stderr, "bench_resample_oiio_floor: %s\n", mean.geterror().c_str());
    return 1;
  }
  return 0;
}

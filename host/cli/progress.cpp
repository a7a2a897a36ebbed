#include "progress.hpp"

#include <algorithm>
#include <cstdio>

namespace accumcl::cli {

std::string seconds_text(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1f s", s);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

void show_progress(std::int64_t done, std::int64_t total, double elapsed) {
  show_progress(done, total, 0, 0, elapsed);
}

void show_progress(std::int64_t done, std::int64_t total, std::int64_t passes_done, std::int64_t passes,
                   double elapsed) {
  constexpr int kWidth = 30;
  const double part = passes > 0 ? double(passes_done) / double(passes) : 0.0;
  const double f = std::clamp((double(done) + part) / double(std::max<std::int64_t>(total, 1)), 0.0, 1.0);
  std::string bar(static_cast<std::size_t>(kWidth * f), '#');
  bar.resize(kWidth, ' ');
  const double eta = f > 0 ? elapsed / f * (1.0 - f) : 0.0;
  char in_frame[64] = "";
  if (passes > 0)
    std::snprintf(in_frame, sizeof in_frame, ", pass %lld/%lld", static_cast<long long>(passes_done),
                  static_cast<long long>(passes));
  std::fprintf(stderr, "\r[%s] %lld/%lld frames%s, %s elapsed, ETA %s  ", bar.c_str(),
               static_cast<long long>(done), static_cast<long long>(total), in_frame,
               seconds_text(elapsed).c_str(), f > 0 ? seconds_text(eta).c_str() : "?");
  std::fflush(stderr);
}

void show_progress(double done, double total, double elapsed, const char* unit) {
  constexpr int kWidth = 30;
  const double f = total > 0 ? std::clamp(done / total, 0.0, 1.0) : 1.0;
  std::string bar(static_cast<std::size_t>(kWidth * f), '#');
  bar.resize(kWidth, ' ');
  const double eta = f > 0 ? elapsed / f * (1.0 - f) : 0.0;
  std::fprintf(stderr, "\r[%s] %3.0f%% %s, %s elapsed, ETA %s  ", bar.c_str(), 100.0 * f, unit,
               seconds_text(elapsed).c_str(), f > 0 ? seconds_text(eta).c_str() : "?");
  std::fflush(stderr);
}

}  // namespace accumcl::cli

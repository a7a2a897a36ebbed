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
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / std::max<std::int64_t>(total, 1));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, ' ');
  const double eta =
      done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(total - done) : 0.0;
  std::fprintf(stderr, "\r[%s] %lld/%lld frames, %s elapsed, ETA %s  ", bar.c_str(),
               static_cast<long long>(done), static_cast<long long>(total),
               seconds_text(elapsed).c_str(), done > 0 ? seconds_text(eta).c_str() : "?");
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

// accumcl filters: the temporal filters' figures, their sampled curves (CSV)
// and a plot of h(t) beside H(f), as in Figure 1 of the paper.
//
// CSV layout (one sample per row, "long" form so filters of different radius
// need no common grid); the filter's spec is always quoted, since specs hold
// commas:
//   filter,curve,x,value
//   "box:width=1",h,-0.625,0        curve h: x = t in frames, value = h(t)
//   "box:width=1",H,0.005,0.99996   curve H: x = f in cycles/frame, value = H(f)
//                                   (its real part for a filter that is not even)
//   "curve:...",Hi,0.005,-0.0157    curve Hi: Im H(f), only for a filter that is not even
//   "comb",delta,0,1                the comb: a unit impulse at t = 0
// Values carry 17 significant digits.
#include "command.hpp"
#include "share_script.hpp"

#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/output_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>


namespace accumcl::cli {
namespace {

namespace fs = std::filesystem;

// The figures' work is bounded so that the command answers within about a
// second (docs/reliability.md): H(f) of the Gaussian and of Lanczos is
// quadrature whose panels follow the cosine, so one value costs about
// radius x max(f, 1) panels, and the half-|H| search evaluates up to 8192.
constexpr double kMaxFiguresRadius = 100;  // frames
// samples x radius x max(fmax, 3): the cosine cycles the sampled H(f) spans.
constexpr double kMaxFiguresWork = 4e6;

struct Options {
  std::vector<std::string> specs;
  std::string csv;
  std::string plot;
  double fmax = 4.0;
  std::string samples_text = "801";
  int samples = 801;
};

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// The first f > 0 where |H(f)| < 1/2: scan in steps of 1/(32 R) up to
// 256/R, then bisect the step where it first drops. None for the comb (and
// for any filter whose |H| stays above 1/2 that far).
std::optional<double> half_frequency(const Filter& filter) {
  if (filter.is_comb()) return std::nullopt;
  const double r = filter.radius();
  const double step = 1.0 / (32.0 * r);
  double lo = 0.0;
  for (int i = 1; i <= 256 * 32; ++i) {
    const double f = step * i;
    if (std::abs(filter.transform(f)) < 0.5) {
      double hi = f;
      for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (std::abs(filter.transform(mid)) < 0.5 ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    lo = f;
  }
  return std::nullopt;
}

void print_table(const std::vector<std::shared_ptr<const Filter>>& filters) {
  std::size_t width = 4;
  for (const auto& f : filters) width = std::max(width, f->spec().size());
  const char* heads[] = {"radius", "int|h|", "neg.area", "H(0.5)", "H(1)", "H(2)", "H(3)", "f(|H|<0.5)"};
  std::printf("%-*s", static_cast<int>(width), "spec");
  for (const char* h : heads) std::printf("  %12s", h);
  std::printf("\n");
  for (const auto& f : filters) {
    std::printf("%-*s", static_cast<int>(width), f->spec().c_str());
    const double neg = std::max(0.0, f->negative_area());
    // H is real for an even filter; for one that is not, |H| (its phase is
    // the delay of the shutter's centre of mass, and more).
    auto H = [&](double fr) { return f->is_even() ? f->frequency_response(fr) : std::abs(f->transform(fr)); };
    const double cols[] = {f->radius(), f->abs_integral(), neg < 1e-15 ? 0.0 : neg, H(0.5), H(1.0), H(2.0), H(3.0)};
    // Magnitudes below 5e-15 are rounding noise of an exact zero (sinc at an
    // integer, say) and print as 0.
    for (double v : cols) std::printf("  %12s", fmt("%.6g", std::abs(v) < 5e-15 ? 0.0 : v).c_str());
    const std::optional<double> half = half_frequency(*f);
    std::printf("  %12s\n", half ? fmt("%.6g", *half).c_str() : "none");
  }
  for (const auto& f : filters)
    if (!f->is_even())
      std::printf("(%s is not even, over [%s, %s]: its H columns are |H(f)|)\n", f->spec().c_str(),
                  fmt("%.6g", f->support_begin()).c_str(), fmt("%.6g", f->support_end()).c_str());
}

void write_csv(std::ostream& out, const std::vector<std::shared_ptr<const Filter>>& filters,
               const Options& opt) {
  out << "filter,curve,x,value\n";
  auto row = [&](const std::string& spec, const char* curve, double x, double v) {
    out << '"' << spec << "\"," << curve << ',' << fmt("%.17g", x) << ',' << fmt("%.17g", v) << '\n';
  };
  for (const auto& f : filters) {
    const std::string spec = f->spec();
    if (f->is_comb()) {
      row(spec, "delta", 0.0, 1.0);
    } else {
      // t over 1.25 times [-R, R], plus both edges of the support from
      // either side so a box plots as a box, and a curve's points.
      const double r = f->radius();
      std::vector<double> ts;
      const int n = opt.samples;
      for (int i = 0; i < n; ++i) ts.push_back(-1.25 * r + 2.5 * r * i / (n - 1));
      if (!f->is_even())
        for (double b : f->breakpoints()) ts.push_back(b);
      const double inf = HUGE_VAL;
      for (auto [e, out] : {std::pair{f->support_begin(), -inf}, std::pair{f->support_end(), inf}}) {
        ts.push_back(e);
        ts.push_back(std::nextafter(e, out));
      }
      std::sort(ts.begin(), ts.end());
      ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
      for (double t : ts) row(spec, "h", t, f->evaluate(t));
    }
    for (int i = 0; i < opt.samples; ++i) {
      const double fr = opt.fmax * i / (opt.samples - 1);
      row(spec, "H", fr, f->frequency_response(fr));
    }
    if (!f->is_even())
      for (int i = 0; i < opt.samples; ++i) {
        const double fr = opt.fmax * i / (opt.samples - 1);
        row(spec, "Hi", fr, f->transform(fr).imag());
      }
  }
  if (!out) throw IoError("writing the filter CSV failed");
}

// An output file's directory must exist and the name must not be one:
// checked before the figures, so that the failure is one line, at once
// (Python would say it in a traceback, after the work).
void check_output_file(const std::string& option, const std::string& path) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(option + " " + path + ": no directory " + dir.string());
  if (fs::is_directory(p, ec)) throw InputError(option + " " + path + ": is a directory");
}

// The CSV under a temporary name beside `path`, renamed into place once
// complete, so that a full disk or a failed write leaves no partial file.
void write_csv_file(const std::string& path, const std::vector<std::shared_ptr<const Filter>>& filters,
                    const Options& opt) {
  std::ostringstream text;
  write_csv(text, filters, opt);
  write_text_atomically(path, text.str());
}

// Runs plot_filters.py CSV PNG (host/cli/share_script.hpp says where it is found).
void run_plot(const fs::path& csv, const std::string& png) {
  run_python(share_script("plot_filters.py"), {csv.string(), png}, "plotting");
}

Subcommand setup(CLI::App& root) {
  auto opt = std::make_shared<Options>();
  CLI::App* app = root.add_subcommand(
      "filters", "Print each temporal filter's radius, integral of |h|, negative area and H(f)");
  app->add_option("--filter", opt->specs,
                  "Filter spec NAME[:key=value,...] (repeatable; default: every filter with its defaults)");
  CLI::Option* csv =
      app->add_option("--csv", opt->csv, "Write the sampled h(t) and H(f) as CSV to FILE (no FILE or '-': stdout)")
          ->expected(0, 1);
  app->add_option("--plot", opt->plot, "Draw h(t) beside H(f) into FILE.png (needs /usr/bin/python3 with matplotlib)");
  app->add_option("--fmax", opt->fmax, "Largest frequency of the sampled H(f), cycles/frame")
      ->check(CLI::PositiveNumber);
  app->add_option("--samples", opt->samples_text, "Samples per curve in the CSV and the plot, 3 to 1000000")
      ->type_name("N")
      ->capture_default_str();
  return {app, [opt, csv] {
            opt->samples = static_cast<int>(parse_count("--samples", opt->samples_text, 3, 1000000));
            // CLI::PositiveNumber lets NaN through (NaN <= 0 is false).
            if (!std::isfinite(opt->fmax))
              throw InputError("--fmax: " + fmt("%g", opt->fmax) + " is not a finite positive number");
            if (!opt->plot.empty()) check_output_file("--plot", opt->plot);
            if (csv->count() > 0 && !opt->csv.empty() && opt->csv != "-") check_output_file("--csv", opt->csv);
            std::vector<std::string> specs = opt->specs;
            if (specs.empty())
              for (const std::string& name : filter_names())
                if (parse_filter(name)->name() == name) specs.push_back(name);  // aliases left out
            std::vector<std::shared_ptr<const Filter>> filters;
            for (const std::string& s : specs) {
              std::string message;
              filters.push_back(parse_filter(s, &message));
              if (!message.empty()) note(message);
              const Filter& f = *filters.back();
              const double r = f.radius();
              if (r > kMaxFiguresRadius)
                throw InputError("--filter " + echo(f.spec()) + ": a radius of " + fmt("%g", r) +
                                 " frames is beyond the figures this command computes (radius at most " +
                                 fmt("%g", kMaxFiguresRadius) + " frames)");
              const bool sampled = csv->count() > 0 || !opt->plot.empty();
              const double work = double(opt->samples) * r * std::max(opt->fmax, 3.0);
              if (sampled && work > kMaxFiguresWork)
                throw InputError("--fmax " + fmt("%g", opt->fmax) + ": sampling H(f) of " + echo(f.spec()) + " at " +
                                 std::to_string(opt->samples) + " frequencies is too much work (samples x radius x "
                                 "max(fmax, 3) = " + fmt("%.3g", work) + ", at most " + fmt("%g", kMaxFiguresWork) +
                                 "); lower --fmax or --samples");
            }
            const bool csv_stdout = csv->count() > 0 && (opt->csv.empty() || opt->csv == "-");
            if (!csv_stdout) print_table(filters);
            std::fflush(stdout);
            if (csv_stdout) {
              write_csv(std::cout, filters, *opt);
            } else if (csv->count() > 0) {
              write_csv_file(opt->csv, filters, *opt);
              std::cout << "wrote " << opt->csv << "\n";
            }
            if (!opt->plot.empty()) {
              // Registered before it exists, so that Ctrl-C removes it too.
              const ScratchFile tmp(
                  (fs::temp_directory_path() / ("accumcl-filters-" + std::to_string(::getpid()) + ".csv"))
                      .string());
              {
                std::ofstream out(tmp.path());
                if (!out) throw IoError("cannot write " + tmp.path());
                write_csv(out, filters, *opt);
              }
              run_plot(tmp.path(), opt->plot);
              if (!csv_stdout) std::cout << "wrote " << opt->plot << "\n";
            }
            return 0;
          }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(20, setup);
}  // namespace accumcl::cli

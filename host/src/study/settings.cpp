// The sweep: its option lists and the settings they make.
#include "accumcl/study.hpp"

#include "accumcl/error.hpp"

#include <string>
#include <vector>

namespace accumcl::study {

// --- lists ------------------------------------------------------------------

std::vector<std::string> split_list(std::string_view list, const std::string& option) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string item(list.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                                : comma - start));
    if (item.empty())
      throw InputError(option + ": empty item in '" + std::string(list) + "'");
    out.push_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<std::string> split_filter_list(std::string_view list) {
  std::vector<std::string> out;
  for (const std::string& item : split_list(list, "--filters")) {
    const bool continues = item.find(':') == std::string::npos && item.find('=') != std::string::npos;
    if (!continues) {
      out.push_back(item);
      continue;
    }
    if (out.empty())
      throw InputError("--filters: '" + item + "' continues a filter's parameters, but no filter comes before it");
    out.back() += (out.back().find(':') == std::string::npos ? ":" : ",") + item;
  }
  return out;
}

std::vector<Hardware> default_hardware() {
  return {parse_hardware("accum"), parse_hardware("tbuffer:2"), parse_hardware("tbuffer:4"),
          parse_hardware("tbuffer:8")};
}

std::vector<Setting> enumerate_settings(const Plan& plan, std::vector<std::string>* skipped) {
  std::vector<Setting> out;
  const std::vector<Hardware> hardware = plan.hardware.empty() ? default_hardware() : plan.hardware;
  for (const auto& filter : plan.filters)
    for (const Hardware& hw : hardware) {
      const bool tbuffer = hw.kind == Hardware::Kind::TBuffer;
      if (tbuffer && filter->negative_area() > 0) {
        if (skipped)
          skipped->push_back(filter->spec() + " on " + to_string(hw) +
                             ": the T-buffer averages equal positive weights and cannot subtract "
                             "the filter's negative lobes");
        continue;
      }
      for (Weighting w : plan.weightings)
        for (PointSet p : plan.points)
          for (std::int64_t n : plan.samples) {
            if (tbuffer && (w != Weighting::Importance || n != hw.buffers)) continue;
            for (AccumFormat a : plan.accum) {
              // The T-buffer's buffers are colour buffers: no accumulation format.
              if (tbuffer && a != plan.accum.front()) continue;
              Setting s;
              s.filter = filter;
              s.weighting = w;
              s.points = p;
              s.samples = n;
              s.hardware = hw;
              s.accum = a;
              out.push_back(s);
            }
          }
    }
  return out;
}

}  // namespace accumcl::study

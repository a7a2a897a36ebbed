// The registry of integrator kinds (accumcl/integrator_kind.hpp).
#include "accumcl/error.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/render_options.hpp"

#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <stdexcept>

namespace accumcl {
namespace {

std::vector<std::unique_ptr<IntegratorKind>>& registered() {
  static std::vector<std::unique_ptr<IntegratorKind>> kinds;
  return kinds;
}

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void IntegratorKind::check_bands(const AccumConfig&, int) const {}

std::vector<std::string> IntegratorKind::option_notes(const std::function<bool(const std::string&)>& given,
                                                      const std::vector<std::string>& schedule_notes) const {
  std::vector<std::string> notes = has_passes() ? schedule_notes : std::vector<std::string>{};
  std::string ignored;
  for (const std::string& opt : ignored_options())
    if (given(opt)) ignored += (ignored.empty() ? "" : ", ") + opt;
  if (!ignored.empty())
    notes.push_back("--integrate " + name() + " " + ignored_because() + ": it ignores " + ignored);
  return notes;
}

void IntegratorKind::check_split(const RenderOptions&, const AccumConfig&) const {
  throw InputError("--integrate " + name() + " has no passes to split: use --split frames");
}

std::vector<const IntegratorKind*> integrator_kinds() {
  std::vector<const IntegratorKind*> all = {&passes_kind(), &exact_kind(), &auto_kind()};
  const std::lock_guard<std::mutex> lock(registry_mutex());
  for (const auto& k : registered()) all.push_back(k.get());
  return all;
}

const IntegratorKind& integrator_kind(std::string_view name) {
  std::string words;
  for (const IntegratorKind* k : integrator_kinds()) {
    if (k == &auto_kind()) continue;  // selected by --samples auto, not by --integrate
    if (k->name() == name) return *k;
    words += (words.empty() ? "" : " or ") + k->name();
  }
  throw InputError("--integrate " + std::string(name) + ": expected " + words);
}

const IntegratorKind& integrator_kind_of(const RenderOptions& o) {
  if (o.auto_samples) return auto_kind();
  return integrator_kind(o.integrate.name);
}

void register_integrator_kind(std::unique_ptr<IntegratorKind> kind) {
  if (!kind) throw std::invalid_argument("register_integrator_kind: no kind");
  for (const IntegratorKind* k : integrator_kinds())
    if (k->name() == kind->name())
      throw std::invalid_argument("register_integrator_kind: '" + kind->name() + "' is taken");
  const std::lock_guard<std::mutex> lock(registry_mutex());
  registered().push_back(std::move(kind));
}

std::string printf_text(const char* format, ...) {
  char line[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof line, format, args);
  va_end(args);
  return line;
}

}  // namespace accumcl

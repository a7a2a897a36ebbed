// libFuzzer target: filter specs, parse_filter ("gaussian:sigma=0.5,radius=1.5").
// An accepted spec must give a filter with a finite radius within
// kMaxFilterRadius whose spec() parses again to the same spec().
#include "fuzz_common.hpp"

#include "accumcl/filter.hpp"

#include <cmath>

using namespace accumcl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string spec = fuzz::text_of(data, size);
  std::shared_ptr<const Filter> f;
  std::string note;
  if (!fuzz::accepts([&] { f = parse_filter(spec, &note); })) return 0;
  FUZZ_CHECK(f != nullptr, spec);
  const double r = f->radius();
  FUZZ_CHECK(std::isfinite(r) && r >= 0 && r <= kMaxFilterRadius, spec);
  FUZZ_CHECK(std::isfinite(f->evaluate(0.0)) && std::isfinite(f->evaluate(0.5 * r)), spec);
  FUZZ_CHECK(std::isfinite(f->integral()), spec);
  const std::string canonical = f->spec();
  std::shared_ptr<const Filter> g;
  FUZZ_CHECK(fuzz::accepts([&] { g = parse_filter(canonical); }), spec + " -> " + canonical);
  FUZZ_CHECK(g->spec() == canonical, spec + " -> " + canonical + " -> " + g->spec());
  FUZZ_CHECK(g->name() == f->name(), spec);
  return 0;
}

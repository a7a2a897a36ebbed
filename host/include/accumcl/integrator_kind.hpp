// Kinds of integrator, in a registry: what `render --integrate NAME` (and
// `--samples auto`, which selects its own kind) can make a frame with. As
// filter.hpp's FilterKind, each kind is one object that knows its name, the
// option combinations it refuses (the only place where they are refused),
// the options it ignores, what its buffers need per frame row (for bands),
// how to create its integrator and its part of the summary line. The
// Renderer asks the kind and never branches on which one it has.
//
// Built in: "passes" (the emulated hardware: multi-pass, --fused, the
// T-buffer), "exact" (the N = infinity limit, accumcl/exact.hpp) and "auto"
// (--samples auto, accumcl/adaptive.hpp; not an --integrate word: the
// schedule option selects it). register_integrator_kind adds more.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/render_stats.hpp"
#include "accumcl/schedule.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {

struct RenderOptions;
struct Scene;
class Renderer;

// What a kind's create() gets; the references outlive the integrator (the
// Renderer owns them).
struct IntegratorSetup {
  const Device& device;
  const Scene& scene;
  const RenderOptions& options;  // resolved: filter, spatial filter and pass count set
  const AccumConfig& band;       // the buffers: the frame's width, one band's rows
  const std::vector<SpatialSample>& pattern;
  std::function<Schedule(std::int64_t frame)> schedule;  // the frame's passes
};

// The kind's parts of `accumcl render`'s summary line, "rendered N frames
// (WxH, <inside>, S spatial samples per pixel) in T s: <rates>", and the
// notes it prints after it.
struct SummaryParts {
  std::string inside;
  std::string rates;
  std::vector<std::string> notes;
};

class IntegratorKind {
 public:
  virtual ~IntegratorKind() = default;
  // Its --integrate word ("passes", "exact"; "auto" for --samples auto).
  virtual std::string name() const = 0;
  // Whether the kind draws a schedule of passes (so that --joint point-
  // samples them and the schedule's notes and weight warnings apply).
  virtual bool has_passes() const = 0;
  // Options it ignores, as the command spells them ("--accum"): given, the
  // command notes that they are ignored.
  virtual std::vector<std::string> ignored_options() const { return {}; }
  // Why, for that note ("--integrate NAME <why>: it ignores --accum").
  virtual std::string ignored_because() const { return "has no use for them"; }
  // What the command notes about its options: the ignored ones it was
  // given (`given` says which), and for a kind with passes the schedule
  // options' own notes.
  std::vector<std::string> option_notes(const std::function<bool(const std::string&)>& given,
                                        const std::vector<std::string>& schedule_notes) const;
  // The kind's defaults for the options the user did not give (`given` says
  // which were): --samples auto's nested Sobol' points, equal weights and
  // fp64 sums. For the command, before the Renderer.
  virtual void defaults(RenderOptions&, const std::function<bool(const std::string&)>& /*given*/) const {}
  // Sets what the kind decides itself in the options (the pass count of
  // --samples auto) before check().
  virtual void resolve(RenderOptions&) const {}
  // Throws InputError for an option combination the kind cannot render,
  // with the message the user sees. The only place where one is refused.
  virtual void check(const RenderOptions& o, const AccumConfig& frame) const = 0;
  // Likewise for what the scene holds (a 3D scene where the kind does not
  // reach meshes); right after check().
  virtual void check_scene(const Scene&, const RenderOptions&) const {}
  // Bytes of each of its device buffers per frame row.
  virtual std::vector<std::uint64_t> row_bytes(const RenderOptions& o, const AccumConfig& frame) const = 0;
  // Throws InputError when a frame must not be drawn in bands of `rows`
  // rows (rows < the frame's height).
  virtual void check_bands(const AccumConfig& frame, int rows) const;
  // Throws InputError naming what --split passes cannot cut up.
  virtual void check_split(const RenderOptions& o, const AccumConfig& frame) const;
  virtual std::unique_ptr<Integrator> create(const IntegratorSetup& s) const = 0;
  // Images `render --verbose` writes beside each frame (their suffixes,
  // "passes": NAME.passes.exr); none by default.
  virtual std::vector<std::string> side_images() const { return {}; }
  virtual SummaryParts summary(const RenderStats& s, const RenderOptions& o, const AccumConfig& frame,
                               std::size_t spatial_samples) const = 0;
};

// Every kind, built-in ones first, then the registered ones in order.
std::vector<const IntegratorKind*> integrator_kinds();
// The kind of that --integrate word (any but "auto"); InputError listing
// the words otherwise.
const IntegratorKind& integrator_kind(std::string_view name);
// The kind the options select: "auto" with --samples auto, else --integrate's.
const IntegratorKind& integrator_kind_of(const RenderOptions& o);
// Adds a kind (std::invalid_argument when its name is taken). Call it
// before any Renderer is made, e.g. from a static object's constructor.
void register_integrator_kind(std::unique_ptr<IntegratorKind> kind);

// The built-in kinds (host/src/integrators/).
const IntegratorKind& passes_kind();
const IntegratorKind& exact_kind();
const IntegratorKind& auto_kind();

// printf into a string (at most 511 characters), for the summary's parts.
std::string printf_text(const char* format, ...) __attribute__((format(printf, 1, 2)));
// "s" unless n == 1, for the summary's words.
inline const char* plural(std::int64_t n) { return n == 1 ? "" : "s"; }

}  // namespace accumcl

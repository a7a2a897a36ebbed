// run_study (accumcl/study.hpp): the sweep's references, the rows already in
// results.csv, the settings still to run (alone, or shared out over ranks),
// and the files written at the end. One StudyRun holds the state the steps
// share; run_study calls them in order.
#include "study_internal.hpp"

#include "accumcl/error.hpp"
#include "accumcl/output_file.hpp"
#include "accumcl/renderer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace accumcl::study {

using namespace internal;
namespace fs = std::filesystem;

namespace {

class StudyRun {
 public:
  StudyRun(const Device& device, const Plan& plan, const std::string& dir, const Callbacks& cb);
  ~StudyRun() {
    if (out_ >= 0) ::close(out_);
  }
  StudyRun(const StudyRun&) = delete;
  StudyRun& operator=(const StudyRun&) = delete;

  void open_directory();
  void compute_references();
  void read_results();
  void plan_rows();
  void open_results();
  void count_reused();
  void run_alone();
  void run_spread();
  Outcome finish();

 private:
  using Seeds = std::vector<std::optional<std::uint64_t>>;
  Seeds seeds_of(const Setting& s) const;
  double work_of(const Setting& s) const;
  void progress() const {
    if (cb_.progress) cb_.progress(done_work_, total_work_);
  }
  // Runs the step on every rank and agrees on its outcome (one process: f()).
  void step(const std::function<void()>& f) const {
    if (spread_) cb_.ranks.step(f);
    else f();
  }
  Row planned_row(const Setting& s, std::int64_t frame, const std::optional<std::uint64_t>& seed,
                  const Reference& ref) const;
  std::vector<std::unique_ptr<Renderer>> renderers_of(const Setting& s) const;
  bool run_setting(std::size_t si, std::string* refused);
  void measure_frame(const Setting& s, std::int64_t k, std::vector<std::unique_ptr<Renderer>>& renderers,
                     std::vector<Row>& rows, std::size_t& row);
  void append(std::size_t si);
  std::string run_round_share(const std::vector<std::size_t>& mine);
  void take_round(const std::vector<std::string>& all, std::size_t begin, std::size_t end);

  const Device& device_;
  const Plan& plan_;
  const std::string dir_;
  const Callbacks& cb_;
  const bool spread_, root_;
  Outcome outcome_;
  std::vector<Setting> settings_;
  std::string scene_text_;
  Scene scene_;
  double period_ = 0;
  std::string path_;
  fs::path results_;
  std::map<std::pair<std::string, std::int64_t>, Reference> reference_;
  std::map<std::int64_t, Phasor> still_;
  std::map<std::string, std::pair<Row, std::string>> existing_;  // run key -> row, its line
  std::vector<std::vector<Row>> planned_;  // each setting's runs (frame-major, then seed)
  std::vector<bool> present_, computed_;
  std::set<std::string> redo_;  // run keys of rows to drop from results.csv
  std::vector<std::size_t> todo_;
  std::set<std::string> warmed_;  // kernels already built and run once
  double total_work_ = 0, done_work_ = 0;
  int out_ = -1;  // results.csv, appended (rank 0)
};

StudyRun::StudyRun(const Device& device, const Plan& plan, const std::string& dir, const Callbacks& cb)
    : device_(device),
      plan_(plan),
      dir_(dir),
      cb_(cb),
      spread_(cb.ranks.size > 1),
      root_(cb.ranks.rank == 0) {
  settings_ = enumerate_settings(plan, &outcome_.skipped);
  outcome_.settings = std::int64_t(settings_.size());
  if (settings_.empty())
    throw InputError("the sweep has no rows to run: T-buffer rows need --weightings importance, a "
                     "--samples value equal to the T-buffer's size (2, 4 or 8) and a filter "
                     "without negative lobes");
  if (plan.frames.size() <= 0) throw InputError("--frames: no frames to study");
  if (plan.repeats < 1 || plan.seeds < 1) throw InputError("--repeats and --seeds must be at least 1");
  // The ranks (study.hpp's Ranks): one process runs every step itself.
  const Ranks& ranks = cb.ranks;
  if (spread_ && (!ranks.step || !ranks.gather || ranks.rank < 0 || ranks.rank >= ranks.size))
    throw std::invalid_argument("run_study: Ranks of size " + std::to_string(ranks.size) +
                                " without its collectives or with rank " + std::to_string(ranks.rank));
  // The scene the key holds is the scene rendered: one read of the file.
  scene_text_ = read_text(plan.scene_path);
  const std::string scene_dir = fs::path(plan.scene_path).parent_path().string();
  scene_ = parse_scene(scene_text_, scene_dir.empty() ? "." : scene_dir, plan.scene_path);
  period_ = fence_period(scene_);
  path_ = plan.fused ? "fused" : "multipass";
  results_ = fs::path(dir) / "results.csv";
}

// Rank 0 makes the folders and takes DIR's lock (held while the outcome
// lives); the others wait for it (the step's agreement).
void StudyRun::open_directory() {
  std::shared_ptr<DirectoryLock> lock;
  step([&] {
    if (!root_) return;
    make_writable_directory(dir_, "--out " + dir_);
    lock = std::make_shared<DirectoryLock>(dir_);
    const fs::path ref_dir = fs::path(dir_) / "reference";
    std::error_code ec;
    if (fs::exists(ref_dir, ec) && !fs::is_directory(ref_dir, ec))
      throw InputError("--out " + dir_ + ": " + ref_dir.string() +
                       " is not a directory (the study keeps its references there): move it away");
    make_writable_directory(ref_dir.string(), "--out " + dir_);
  });
  outcome_.lock = lock;
}

// The references, per filter and frame, and the still fence's phasor per
// frame (the comb, exact where it can be). Spread over ranks, reference i is
// computed (or found) by rank i mod R first; after the agreement every rank
// reads them all from DIR/reference/.
void StudyRun::compute_references() {
  ReferenceCache refs(device_, plan_, scene_, scene_text_, (fs::path(dir_) / "reference").string(), cb_);
  const std::int64_t max_n = *std::max_element(plan_.samples.begin(), plan_.samples.end());
  const std::int64_t fallback_n = std::min<std::int64_t>(16 * max_n, kMaxSamples);
  struct Wanted {
    std::shared_ptr<const Filter> filter;
    std::int64_t frame, fallback;
  };
  std::vector<Wanted> wanted;
  std::set<std::pair<std::string, std::int64_t>> seen;
  for (const auto& f : plan_.filters)
    for (std::int64_t k = plan_.frames.first; k <= plan_.frames.last; ++k)
      if (seen.insert({f->spec(), k}).second) wanted.push_back({f, k, fallback_n});
  const std::size_t plan_references = wanted.size();
  if (period_ > 0)
    for (std::int64_t k = plan_.frames.first; k <= plan_.frames.last; ++k)
      wanted.push_back({parse_filter("comb"), k, 1});
  const Ranks& ranks = cb_.ranks;
  if (spread_)
    step([&] {
      for (std::size_t i = std::size_t(ranks.rank); i < wanted.size(); i += std::size_t(ranks.size))
        refs.get(wanted[i].filter, wanted[i].frame, wanted[i].fallback);
    });
  step([&] {
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const Wanted& w = wanted[i];
      Reference r = refs.get(w.filter, w.frame, w.fallback);
      if (i < plan_references) reference_[{w.filter->spec(), w.frame}] = std::move(r);
      else still_[w.frame] = fence_fundamental(r.image, period_);
    }
  });
}

// What results.csv already holds (resume), keeping only whole lines. Every
// rank reads it before rank 0 rewrites it (the agreement in between).
void StudyRun::read_results() {
  step([&] {
    if (!fs::exists(results_)) return;
    std::ifstream in(results_);
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
      if (first) {
        first = false;
        if (line != csv_header())
          throw InputError(results_.string() +
                           " has other columns than this version writes: move it away to start afresh");
        continue;
      }
      if (auto r = parse_csv_line(line)) existing_[run_key(*r)] = {*r, line};
    }
  });
}

StudyRun::Seeds StudyRun::seeds_of(const Setting& s) const {
  Seeds seeds;
  if (s.random())
    for (int i = 0; i < plan_.seeds; ++i) seeds.emplace_back(static_cast<std::uint64_t>(i));
  else
    seeds.emplace_back(std::nullopt);
  return seeds;
}

double StudyRun::work_of(const Setting& s) const {
  return double(s.samples) * double(plan_.frames.size()) * double(seeds_of(s).size()) * plan_.repeats;
}

Row StudyRun::planned_row(const Setting& s, std::int64_t frame, const std::optional<std::uint64_t>& seed,
                          const Reference& ref) const {
  Row r;
  r.scene = plan_.scene_name;
  r.frame = frame;
  r.filter = s.filter->spec();
  r.weighting = to_string(s.weighting);
  r.points = to_string(s.points);
  r.samples = s.samples;
  r.hardware = to_string(s.hardware);
  r.accum = to_string(s.accum);
  r.seed = seed;
  r.reference = ref.method;
  r.path = path_;
  r.spatial_samples = plan_.spatial_samples;
  r.reference_key = ref.key;
  return r;
}

// Each setting's runs, with the rows found in results.csv; a setting is
// redone unless every run of it is there.
void StudyRun::plan_rows() {
  for (const Setting& s : settings_) {
    std::vector<Row> rows;
    bool all = true;
    for (std::int64_t k = plan_.frames.first; k <= plan_.frames.last; ++k) {
      const Reference& ref = reference_.at({s.filter->spec(), k});
      for (const auto& seed : seeds_of(s)) {
        Row r = planned_row(s, k, seed, ref);
        const auto it = existing_.find(run_key(r));
        if (it == existing_.end()) all = false;
        else r = it->second.first;
        rows.push_back(r);
      }
    }
    if (!all)
      for (const Row& r : rows) redo_.insert(run_key(r));
    planned_.push_back(std::move(rows));
    present_.push_back(all);
  }
  computed_.assign(settings_.size(), false);
}

// results.csv rewritten without truncated lines and without the rows of
// settings to redo, then opened to append (rank 0).
void StudyRun::open_results() {
  step([&] {
    if (!root_) return;
    std::string text = csv_header() + "\n";
    for (const auto& [key, row_line] : existing_)
      if (!redo_.count(key)) text += row_line.second + "\n";
    write_text_atomically(results_.string(), text);
    out_ = ::open(results_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (out_ < 0) throw IoError("cannot append to " + results_.string() + ": " + std::strerror(errno));
  });
}

// The settings to run, in sweep order; the rows found are reused as they are.
void StudyRun::count_reused() {
  for (const Setting& s : settings_) total_work_ += work_of(s);
  for (std::size_t si = 0; si < settings_.size(); ++si) {
    if (!present_[si]) {
      todo_.push_back(si);
      continue;
    }
    outcome_.reused += std::int64_t(planned_[si].size());
    done_work_ += work_of(settings_[si]);
  }
  progress();
}

// One renderer per seed, each rendering every frame.
std::vector<std::unique_ptr<Renderer>> StudyRun::renderers_of(const Setting& s) const {
  std::vector<std::unique_ptr<Renderer>> renderers;
  for (const auto& seed : seeds_of(s)) {
    RenderOptions o;
    o.filter = s.filter;
    o.schedule.samples = s.samples;
    o.schedule.weighting = s.weighting;
    o.schedule.points = s.points;
    o.schedule.seed = seed.value_or(0);
    o.schedule.shutter_offset = plan_.shutter_offset;
    o.schedule.spatial = plan_.spatial;
    o.spatial_samples = plan_.spatial_samples;
    o.accum.accum = s.accum;
    o.hardware = s.hardware;
    o.fused = plan_.fused;
    renderers.push_back(std::make_unique<Renderer>(device_, scene_, o));
  }
  return renderers;
}

// Frame k of every seed's renderer, timed over the repeats, into rows
// [row, row + seeds); row is moved past them.
void StudyRun::measure_frame(const Setting& s, std::int64_t k, std::vector<std::unique_ptr<Renderer>>& renderers,
                             std::vector<Row>& rows, std::size_t& row) {
  const Reference& ref = reference_.at({s.filter->spec(), k});
  std::vector<Image> images;
  const std::size_t first_row = row;
  for (auto& renderer : renderers) {
    std::vector<double> seconds;
    Image img;
    for (int rep = 0; rep < plan_.repeats; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      Image i = renderer->render(k);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (rep == 0) img = std::move(i);
    }
    Row& r = rows[row++];
    r.error = compare(img, ref.image);
    r.seconds_median = median(seconds);
    r.seconds_min = *std::min_element(seconds.begin(), seconds.end());
    r.seconds_max = *std::max_element(seconds.begin(), seconds.end());
    if (period_ > 0) {
      r.contrast = fundamental_contrast(fence_fundamental(img, period_), still_[k]);
      r.contrast_reference = fundamental_contrast(fence_fundamental(ref.image, period_), still_[k]);
    } else {
      r.contrast = r.contrast_reference = std::numeric_limits<double>::quiet_NaN();
    }
    images.push_back(std::move(img));
    done_work_ += double(s.samples) * plan_.repeats;
    progress();
  }
  const BiasSpread bs = bias_spread(images, ref.image);
  for (std::size_t i = first_row; i < row; ++i) {
    rows[i].bias = bs.bias;
    rows[i].spread = bs.spread;
  }
}

// Runs setting si into planned_[si]; false (and the line for skipped) when
// the schedule or the hardware refuses it (a weighted signed filter whose N
// weights sum to zero): such a setting has no rows.
bool StudyRun::run_setting(std::size_t si, std::string* refused) {
  const Setting& s = settings_[si];
  const double work_before = done_work_;
  try {
    std::vector<std::unique_ptr<Renderer>> renderers = renderers_of(s);
    const std::string kernel = to_string(s.hardware) + "/" + to_string(s.accum) + "/" + path_;
    if (warmed_.insert(kernel).second) renderers.front()->render(plan_.frames.first);
    std::size_t row = 0;
    for (std::int64_t k = plan_.frames.first; k <= plan_.frames.last; ++k)
      measure_frame(s, k, renderers, planned_[si], row);
  } catch (const InputError& e) {
    *refused = describe(s) + ": " + e.what();
    done_work_ = work_before;
    return false;
  }
  done_work_ = work_before;
  return true;
}

// Appends setting si's rows to results.csv (rank 0): one write per
// setting, retried where the kernel takes part of it.
void StudyRun::append(std::size_t si) {
  std::string text;
  for (const Row& r : planned_[si]) text += csv_line(r) + "\n";
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(out_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw IoError("cannot append to " + results_.string() + ": " +
                    (n < 0 ? std::strerror(errno) : "nothing written"));
    done += std::size_t(n);
  }
  outcome_.computed += std::int64_t(planned_[si].size());
  computed_[si] = true;
}

void StudyRun::run_alone() {
  for (std::size_t si : todo_) {
    std::string refused;
    if (run_setting(si, &refused)) append(si);
    else outcome_.skipped.push_back(refused);
    done_work_ += work_of(settings_[si]);
    progress();
  }
}

// A rank's records of the settings it ran in a round: "R si n" and its n
// rows, every double to 17 digits so that rank 0 holds the values the rank
// measured, or "S si why" for a setting without rows.
std::string StudyRun::run_round_share(const std::vector<std::size_t>& mine) {
  std::string records;
  for (std::size_t si : mine) {
    std::string refused;
    if (run_setting(si, &refused)) {
      records += "R " + std::to_string(si) + " " + std::to_string(planned_[si].size()) + "\n";
      for (const Row& r : planned_[si]) records += csv_line_digits(r, 17, 17) + "\n";
    } else {
      for (char& c : refused)
        if (c == '\n') c = ' ';
      records += "S " + std::to_string(si) + " " + refused + "\n";
    }
  }
  return records;
}

// Rank 0: every rank's records of the round todo_[begin, end), its rows
// appended in sweep order.
void StudyRun::take_round(const std::vector<std::string>& all, std::size_t begin, std::size_t end) {
  std::map<std::size_t, std::string> refused;  // setting -> why it has no rows
  std::set<std::size_t> arrived;
  for (std::size_t q = 0; q < all.size(); ++q) {
    std::istringstream in(all[q]);
    auto bad = [&] { return std::logic_error("run_study: rank " + std::to_string(q) + " sent a bad record"); };
    for (std::string head; std::getline(in, head);) {
      std::istringstream h(head);
      char kind = 0;
      std::size_t si = 0;
      if (!(h >> kind >> si) || si >= settings_.size() || !arrived.insert(si).second) throw bad();
      if (kind == 'S') {
        std::string why;
        std::getline(h >> std::ws, why);
        refused[si] = why;
        continue;
      }
      std::size_t n = 0;
      if (kind != 'R' || !(h >> n) || n != planned_[si].size()) throw bad();
      for (std::size_t i = 0; i < n; ++i) {
        std::string line;
        std::optional<Row> r;
        if (!std::getline(in, line) || !(r = parse_csv_line(line))) throw bad();
        planned_[si][i] = std::move(*r);
      }
    }
  }
  for (std::size_t j = begin; j < end; ++j) {
    const std::size_t si = todo_[j];
    if (!arrived.count(si)) throw std::logic_error("run_study: no rank ran setting " + std::to_string(si));
    if (refused.count(si)) outcome_.skipped.push_back(refused[si]);
    else append(si);
    done_work_ += work_of(settings_[si]);
  }
  progress();
}

// Rounds of up to 4 R settings in sweep order, shared out by their work (the
// largest first, each to the rank with the least so far), so that settings
// of different N keep every rank busy; rank 0 appends each round's rows.
void StudyRun::run_spread() {
  const Ranks& ranks = cb_.ranks;
  const std::size_t R = std::size_t(ranks.size), per_round = 4 * R;
  for (std::size_t begin = 0; begin < todo_.size(); begin += per_round) {
    const std::size_t end = std::min(todo_.size(), begin + per_round);
    std::vector<std::size_t> order(todo_.begin() + std::ptrdiff_t(begin), todo_.begin() + std::ptrdiff_t(end));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return work_of(settings_[x]) > work_of(settings_[y]);
    });
    std::vector<double> load(R, 0.0);
    std::vector<std::size_t> mine;
    for (std::size_t si : order) {
      const std::size_t least = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
      load[least] += work_of(settings_[si]);
      if (least == std::size_t(ranks.rank)) mine.push_back(si);
    }
    std::string records;
    step([&] { records = run_round_share(mine); });
    const std::vector<std::string> all = ranks.gather(records);
    step([&] {
      if (root_) take_round(all, begin, end);
    });
  }
}

// Every run of the plan in sweep order (rank 0's outcome under MPI), and
// summary.csv and skipped.txt beside results.csv.
Outcome StudyRun::finish() {
  if (root_)
    for (std::size_t si = 0; si < settings_.size(); ++si)
      if (present_[si] || computed_[si])
        for (Row& r : planned_[si]) outcome_.rows.push_back(std::move(r));
  step([&] {
    if (!root_) return;
    write_summary((fs::path(dir_) / "summary.csv").string(), summarize(outcome_.rows));
    std::string skipped;
    for (const std::string& s : outcome_.skipped) skipped += s + "\n";
    write_text_atomically((fs::path(dir_) / "skipped.txt").string(), skipped);
  });
  return std::move(outcome_);
}

}  // namespace

Outcome run_study(const Device& device, const Plan& plan, const std::string& dir, const Callbacks& cb) {
  StudyRun run(device, plan, dir, cb);
  run.open_directory();
  run.compute_references();
  run.read_results();
  run.plan_rows();
  run.open_results();
  run.count_reused();
  if (cb.ranks.size > 1) run.run_spread();
  else run.run_alone();
  return run.finish();
}

}  // namespace accumcl::study

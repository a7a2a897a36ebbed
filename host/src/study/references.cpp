// The study's references, cached in DIR/reference/ by the hash of what they
// depend on, and the lock that keeps one study at a time in DIR.
#include "study_internal.hpp"

#include "accumcl/error.hpp"
#include "accumcl/output_file.hpp"
#include "accumcl/renderer.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace accumcl::study::internal {

namespace fs = std::filesystem;


std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return s.str();
}

namespace {

// The files a filter reads: curve:file=F names its file in its spec.
std::vector<std::string> files_of(const Filter& f) {
  const std::string prefix = f.name() + ":file=", spec = f.spec();
  if (spec.rfind(prefix, 0) == 0 && spec.size() > prefix.size()) return {spec.substr(prefix.size())};
  return {};
}

// The checksum kept beside a cached image: its shape and its pixels' bytes
// (the floats the EXR holds, which read back bit for bit).
std::string image_stamp(const Image& img) {
  const std::string shape =
      std::to_string(img.width) + "x" + std::to_string(img.height) + "x" + std::to_string(img.channels);
  const std::uint64_t h = fnv1a(
      std::string_view(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(float)),
      fnv1a(shape));
  return "image " + shape + " fnv1a64=" + hex16(h) + "\n";
}

// Whether exact mode's refusal belongs to the scene and the options (and so
// holds for every later study of them): only its event budget, which a
// sample's crossings exceed wherever it runs, and the meshes of a 3D scene,
// which it does not reach (the exact kind's check_scene). A refusal of the environment
// (a device without fp64, ACCUMCL_MAX_ALLOC_BYTES, the memory there is now)
// may not hold next time, and is not remembered.
bool refusal_belongs_to_scene(const std::string& why) {
  return why.find("crosses a sample too often") != std::string::npos ||
         why.find("does not reach meshes") != std::string::npos;
}

}  // namespace

ReferenceCache::ReferenceCache(const Device& device, const Plan& plan, const Scene& scene, const std::string& scene_text,
               std::string dir, const Callbacks& cb)
    : device_(device), plan_(plan), scene_(scene), dir_(std::move(dir)), cb_(cb) {
  std::ostringstream k;
  k.precision(17);
  k << "spatial=" << spatial()->spec() << "\nspatial_samples=" << plan_.spatial_samples
    << "\nshutter_offset=" << plan_.shutter_offset << "\n"
    << file_lines("spatial", *spatial());
  const fs::path base = fs::path(plan.scene_path).parent_path();
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (const ImageObject* s = scene.objects[i].as<ImageObject>()) {
      const fs::path p = fs::path(s->path).is_relative() ? base / s->path : fs::path(s->path);
      k << file_line("objects[" + std::to_string(i) + "].path", p.string());
    }
  // A 3D scene's mesh files, .mtl files, textures, glTF buffers and images.
  if (scene.world)
    for (const std::string& f : scene.world->files) k << file_line("world", f);
  k << "scene=\n" << scene_text;
  common_ = k.str();
}

// The reference of frame k under `filter`: exact where the scene allows it,
// else the fp64 Sobol' render at `fallback_samples` passes.
Reference ReferenceCache::get(const std::shared_ptr<const Filter>& filter, std::int64_t frame,
              std::int64_t fallback_samples) {
  const std::string exact_text = key_text(*filter, frame, "exact");
  const std::string exact_key = fnv1a_hex(exact_text);
  const std::string label = "reference for " + filter->spec() + ", frame " + std::to_string(frame);
  if (auto img = load(exact_key, exact_text, label)) return {std::move(*img), "exact", exact_key};
  const fs::path refused = fs::path(dir_) / (exact_key + ".refused");
  if (!fs::exists(refused)) {
    try {
      Image img = render(filter, frame, nullptr);
      store(exact_key, exact_text, img);
      info(label + ": exact (computed)");
      return {std::move(img), "exact", exact_key};
    } catch (const InputError& e) {
      const bool remembered = refusal_belongs_to_scene(e.what());
      if (remembered) write_text_atomically(refused.string(), std::string(e.what()) + "\n");
      info(label + ": exact integration refused (" + e.what() + "): using Sobol' fp64" +
           (remembered ? "" : " this time"));
    }
  }
  const std::string method = "sobol:N=" + std::to_string(fallback_samples) + ",fp64";
  const std::string text = key_text(*filter, frame, method);
  const std::string key = fnv1a_hex(text);
  if (auto img = load(key, text, label)) return {std::move(*img), method, key};
  Image img = render(filter, frame, &fallback_samples);
  store(key, text, img);
  info(label + ": " + method + " (computed)");
  return {std::move(img), method, key};
}

std::string ReferenceCache::key_text(const Filter& filter, std::int64_t frame, const std::string& method) {
  return "accumcl study reference 2\nmethod=" + method + "\nframe=" + std::to_string(frame) +
         "\nfilter=" + filter.spec() + "\n" + file_lines("filter", filter) + common_;
}

// "file ROLE PATH fnv1a64=HASH" for each file the filter reads.
std::string ReferenceCache::file_lines(const std::string& role, const Filter& f) {
  std::string lines;
  for (const std::string& path : files_of(f)) lines += file_line(role, path);
  return lines;
}
std::string ReferenceCache::file_line(const std::string& role, const std::string& path) {
  auto [it, fresh] = file_hashes_.emplace(path, std::string());
  if (fresh) it->second = fnv1a_hex(read_text(path));
  return "file " + role + " " + path + " fnv1a64=" + it->second + "\n";
}

std::shared_ptr<const Filter> ReferenceCache::spatial() const {
  return plan_.spatial ? plan_.spatial : parse_filter(kDefaultSpatialFilter);
}

// The cached image of `key` when it is there whole: its KEY.txt holds the
// key's text and the stamp of the image read back. Anything else (no
// file, a truncated or replaced image, another text) is computed again.
std::optional<Image> ReferenceCache::load(const std::string& key, const std::string& text, const std::string& label) {
  const fs::path p = fs::path(dir_) / (key + ".exr"), t = fs::path(dir_) / (key + ".txt");
  if (!fs::exists(p)) return std::nullopt;
  try {
    Image img = read_image(p.string());
    if (fs::exists(t) && read_text(t.string()) == text + "\n" + image_stamp(img)) return img;
  } catch (const InputError&) {
    // unreadable (truncated): computed again below
  }
  info(label + ": the cached " + p.filename().string() + " does not match its checksum: computing it again");
  return std::nullopt;
}

// The image first, then the text with its stamp: a KEY.txt is never newer
// than its image.
void ReferenceCache::store(const std::string& key, const std::string& text, const Image& img) {
  write_image((fs::path(dir_) / (key + ".exr")).string(), img);
  write_text_atomically((fs::path(dir_) / (key + ".txt")).string(), text + "\n" + image_stamp(img));
}

Image ReferenceCache::render(const std::shared_ptr<const Filter>& filter, std::int64_t frame,
             const std::int64_t* sobol_samples) {
  RenderOptions o;
  o.filter = filter;
  o.schedule.spatial = spatial();
  o.spatial_samples = plan_.spatial_samples;
  o.schedule.shutter_offset = plan_.shutter_offset;
  if (sobol_samples) {
    o.schedule.samples = *sobol_samples;
    o.schedule.points = PointSet::Sobol;
    o.schedule.weighting = Weighting::Weighted;
    o.accum.accum = AccumFormat::Fp64;
    o.fused = true;
  } else {
    o.integrate = Integrate::Exact;
  }
  Renderer r(device_, scene_, o);
  return r.render(frame);
}

void ReferenceCache::info(const std::string& s) const {
  if (cb_.info) cb_.info(s);
}

DirectoryLock::DirectoryLock(const std::string& dir) {
  const std::string path = (fs::path(dir) / "study.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError("--out " + dir + ": cannot open " + path + " (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int why = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    if (why == EWOULDBLOCK) {
      std::string pid = n > 0 ? std::string(buf, std::size_t(n)) : "?";
      pid = pid.substr(0, pid.find('\n'));
      throw InputError("--out " + dir + ": another study (pid " + pid + ") is writing there (" + path +
                       "): wait for it, or give another --out");
    }
    throw InputError("--out " + dir + ": cannot lock " + path + " (" + std::strerror(why) + ")");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
    const int why = errno;
    ::close(fd_);
    throw IoError("cannot write " + path + " (" + std::strerror(why) + ")");
  }
}

DirectoryLock::~DirectoryLock() { ::close(fd_); }

// The first fence of the scene whose slats are vertical at every time (angle
// 0, no turning): its period, for the contrast columns; 0 when there is none.
double fence_period(const Scene& scene) {
  for (const SceneObject& o : scene.objects)
    if (const Fence* f = o.as<Fence>())
      if (o.angle == 0 && o.motion.angular_velocity == 0 && o.motion.angular_acceleration == 0)
        return f->period;
  return 0;
}

std::string describe(const Setting& s) {
  return s.filter->spec() + " " + to_string(s.weighting) + " " + to_string(s.points) +
         " N=" + std::to_string(s.samples) + " on " + to_string(s.hardware) + " (" +
         to_string(s.accum) + ")";
}


}  // namespace accumcl::study::internal

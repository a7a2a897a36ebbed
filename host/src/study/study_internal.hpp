// What the study's files share inside the library (host/src/study/): the
// hash of its keys and checks, the reference cache, the directory's lock.
#pragma once

#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/study.hpp"

#include "accumcl/hash.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl::study::internal {

// FNV-1a, 64 bits, and its 16 hex digits (accumcl/hash.hpp).
using hash::fnv1a;
using hash::fnv1a_hex;
using hash::hex16;

// A file's bytes; InputError naming it when it cannot be read.
std::string read_text(const std::string& path);

// A row as a CSV line, its metrics to `digits` significant digits and its
// seconds to `seconds_digits`; 17 and 17 carry every double exactly (the rows
// that ranks send to rank 0).
std::string csv_line_digits(const Row& r, int digits, int seconds_digits);

double median(std::vector<double> v);

struct Reference {
  Image image;
  std::string method;  // "exact" or "sobol:N=...,fp64"
  std::string key;
};

// DIR/reference: KEY.exr, the image; KEY.txt, the key's text and then the
// image's stamp; KEY.refused, exact mode's refusal of a scene (the reason).
// KEY is the hash of the text, which holds everything the image depends on,
// files by their contents (docs/study.md, "The reference").
class ReferenceCache {
 public:
  ReferenceCache(const Device& device, const Plan& plan, const Scene& scene, const std::string& scene_text,
                 std::string dir, const Callbacks& cb);

  // The reference of frame k under `filter`: exact where the scene allows it,
  // else the fp64 Sobol' render at `fallback_samples` passes.
  Reference get(const std::shared_ptr<const Filter>& filter, std::int64_t frame, std::int64_t fallback_samples);

 private:
  std::string key_text(const Filter& filter, std::int64_t frame, const std::string& method);
  // "file ROLE PATH fnv1a64=HASH" for each file the filter reads.
  std::string file_lines(const std::string& role, const Filter& f);
  std::string file_line(const std::string& role, const std::string& path);
  std::shared_ptr<const Filter> spatial() const;
  // The cached image of `key` when it is there whole: its KEY.txt holds the
  // key's text and the stamp of the image read back. Anything else (no
  // file, a truncated or replaced image, another text) is computed again.
  std::optional<Image> load(const std::string& key, const std::string& text, const std::string& label);
  // The image first, then the text with its stamp: a KEY.txt is never newer
  // than its image.
  void store(const std::string& key, const std::string& text, const Image& img);
  Image render(const std::shared_ptr<const Filter>& filter, std::int64_t frame, const std::int64_t* sobol_samples);
  void info(const std::string& s) const;

  const Device& device_;
  const Plan& plan_;
  const Scene& scene_;
  std::string dir_;
  const Callbacks& cb_;
  std::string common_;                              // the key's text after the filter's lines
  std::map<std::string, std::string> file_hashes_;  // path -> its contents' hash
};

// DIR/study.lock: one study at a time in a directory. The lock is flock()'s
// on the file, which the kernel drops when its holder ends however it ends,
// so a lock left by a study that died (its pid no longer running) is simply
// taken; the file holds the holder's pid for the message. The file itself
// stays (removing it would let two studies lock two different files).
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

// The first fence of the scene whose slats are vertical at every time (angle
// 0, no turning): its period, for the contrast columns; 0 when there is none.
double fence_period(const Scene& scene);

// A setting in words, for the lines about settings without rows.
std::string describe(const Setting& s);

}  // namespace accumcl::study::internal

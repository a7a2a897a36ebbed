// The OpenCL device layer: the only part of accumcl that talks to OpenCL
// platforms and builds programs.
#pragma once

#include <CL/opencl.hpp>

#include <cstdint>
#include <map>
#include <algorithm>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {

// "CL_OUT_OF_RESOURCES" for -5, "CL_UNKNOWN_ERROR(-1234)" for codes it does not know.
std::string cl_error_name(cl_int code);

// Throws DeviceError("<call> failed: <CL_NAME>") when code != CL_SUCCESS.
void check_cl(cl_int code, std::string_view call);


struct DeviceInfo {
  int index = -1;               // flat index over all platforms, as --device takes it
  std::string platform;
  std::string platform_version;
  std::string name;
  std::string version;          // CL_DEVICE_VERSION
  std::string driver_version;
  cl_device_type type = 0;
  unsigned compute_units = 0;
  std::uint64_t global_mem = 0;
  std::uint64_t max_alloc = 0;
  std::size_t max_work_group = 0;
  bool fp64 = false;
  bool fp16 = false;
};

// Every device of every platform, in platform order. Throws DeviceError with
// an installation hint when no platform exists.
std::vector<DeviceInfo> list_devices();

std::string device_type_name(cl_device_type type);

// $ACCUMCL_DEVICE as a device index: -1 when unset or empty; InputError
// naming it when it is not a whole number from 0 to INT_MAX (as --device).
int device_from_environment();
// The index Device::open(-1) takes among `devices` (list_devices()): $ACCUMCL_DEVICE
// when set (and `use_environment`), else the first CPU device, else 0; -1
// when there is none. Throws InputError when $ACCUMCL_DEVICE is no index or
// names no device of the list.
int default_device_index(const std::vector<DeviceInfo>& devices, bool use_environment = true);

// The source of kernels/<name> (e.g. "accum.cl"): from $ACCUMCL_KERNEL_DIR when
// that is set, else the copy embedded at build time.
std::string kernel_source(const std::string& name);
// The embedded kernel files in a folder of kernels/ ("objects"), sorted by name.
std::vector<std::string> kernel_files_under(const std::string& folder);

// Where Device::program keeps built program binaries: $ACCUMCL_CACHE_DIR
// (set but empty: no cache), else $XDG_CACHE_HOME/accumcl, else
// $HOME/.cache/accumcl; empty when none is set.
std::string program_cache_dir();

// How this process's programs were made through the on-disk cache (build
// from source or stored binary): programs built from a stored binary,
// built from source, binaries stored after a build, and stored files passed
// over (corrupt, refused by the driver, a PoCL binary whose records do not
// fit it). Counts only grow; tests and ACCUMCL_CACHE_LOG read differences.
struct ProgramCacheCounts {
  int from_cache = 0, from_source = 0, stored = 0, passed_over = 0;
};
ProgramCacheCounts program_cache_counts();

class Device {
 public:
  // index >= 0: that device; index < 0: $ACCUMCL_DEVICE if set, else the first
  // CPU device (PoCL), else the first device of any type. An index (or
  // $ACCUMCL_DEVICE) past the last device is an InputError naming its source.
  static Device open(int index = -1);

  const DeviceInfo& info() const { return impl_->info; }
  const cl::Device& device() const { return impl_->device; }
  const cl::Context& context() const { return impl_->context; }
  // In order, with profiling enabled.
  const cl::CommandQueue& queue() const { return impl_->queue; }

  // A read-only buffer holding `data` (at least 16 bytes: OpenCL refuses 0).
  template <class T>
  cl::Buffer upload(const std::vector<T>& data) const {
    const std::size_t bytes = std::max<std::size_t>(data.size() * sizeof(T), 16);
    cl::Buffer b(context(), CL_MEM_READ_ONLY, bytes);
    if (!data.empty()) queue().enqueueWriteBuffer(b, CL_TRUE, 0, data.size() * sizeof(T), data.data());
    return b;
  }

  // Builds the concatenation of the named kernel files with `options`
  // (and -cl-std=CL1.2). Cached per (names, options) in memory, and on disk
  // (program_cache_dir(): the binary, keyed by the FNV-1a of the source, the
  // options, the platform, the device and its driver version); a cache that
  // cannot be read or written, or holds a bad binary, is passed over.
  cl::Program program(const std::vector<std::string>& kernel_files,
                      const std::string& options = "") const;

  // Builds a program from source text (not cached). Throws BuildError with the
  // build log on failure.
  cl::Program build_source(const std::string& source, const std::string& options = "") const;

 private:
  // build_source through the on-disk cache.
  cl::Program build_cached(const std::string& source, const std::string& options) const;
  struct Impl {
    DeviceInfo info;
    cl::Device device;
    cl::Context context;
    cl::CommandQueue queue;
    std::mutex mutex;
    std::map<std::string, cl::Program> programs;
  };
  explicit Device(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

// Writes `data` into `buffer` (device read-only), first growing it to the
// data's size (at least 16 bytes) where `capacity`, its size in bytes, is
// smaller: the per-frame uploads of the pass renderers.
template <class T>
void upload_into(const Device& device, cl::Buffer& buffer, std::size_t& capacity,
                 const std::vector<T>& data) {
  const std::size_t bytes = std::max<std::size_t>(data.size() * sizeof(T), 16);
  if (bytes > capacity) {
    buffer = cl::Buffer(device.context(), CL_MEM_READ_ONLY, bytes);
    capacity = bytes;
  }
  if (!data.empty())
    device.queue().enqueueWriteBuffer(buffer, CL_TRUE, 0, data.size() * sizeof(T), data.data());
}

}  // namespace accumcl

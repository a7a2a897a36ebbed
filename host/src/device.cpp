#include "accumcl/device.hpp"

#include "accumcl/count.hpp"
#include "accumcl/error.hpp"
#include "accumcl/hash.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

namespace accumcl {
namespace detail {
const std::map<std::string, std::string>& embedded_kernels();
}

std::string cl_error_name(cl_int code) {
  switch (code) {
#define ACCUMCL_CL_CASE(x) \
  case x:                  \
    return #x;
    ACCUMCL_CL_CASE(CL_SUCCESS)
    ACCUMCL_CL_CASE(CL_DEVICE_NOT_FOUND)
    ACCUMCL_CL_CASE(CL_DEVICE_NOT_AVAILABLE)
    ACCUMCL_CL_CASE(CL_COMPILER_NOT_AVAILABLE)
    ACCUMCL_CL_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    ACCUMCL_CL_CASE(CL_OUT_OF_RESOURCES)
    ACCUMCL_CL_CASE(CL_OUT_OF_HOST_MEMORY)
    ACCUMCL_CL_CASE(CL_PROFILING_INFO_NOT_AVAILABLE)
    ACCUMCL_CL_CASE(CL_MEM_COPY_OVERLAP)
    ACCUMCL_CL_CASE(CL_IMAGE_FORMAT_MISMATCH)
    ACCUMCL_CL_CASE(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    ACCUMCL_CL_CASE(CL_BUILD_PROGRAM_FAILURE)
    ACCUMCL_CL_CASE(CL_MAP_FAILURE)
    ACCUMCL_CL_CASE(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    ACCUMCL_CL_CASE(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    ACCUMCL_CL_CASE(CL_COMPILE_PROGRAM_FAILURE)
    ACCUMCL_CL_CASE(CL_LINKER_NOT_AVAILABLE)
    ACCUMCL_CL_CASE(CL_LINK_PROGRAM_FAILURE)
    ACCUMCL_CL_CASE(CL_DEVICE_PARTITION_FAILED)
    ACCUMCL_CL_CASE(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    ACCUMCL_CL_CASE(CL_INVALID_VALUE)
    ACCUMCL_CL_CASE(CL_INVALID_DEVICE_TYPE)
    ACCUMCL_CL_CASE(CL_INVALID_PLATFORM)
    ACCUMCL_CL_CASE(CL_INVALID_DEVICE)
    ACCUMCL_CL_CASE(CL_INVALID_CONTEXT)
    ACCUMCL_CL_CASE(CL_INVALID_QUEUE_PROPERTIES)
    ACCUMCL_CL_CASE(CL_INVALID_COMMAND_QUEUE)
    ACCUMCL_CL_CASE(CL_INVALID_HOST_PTR)
    ACCUMCL_CL_CASE(CL_INVALID_MEM_OBJECT)
    ACCUMCL_CL_CASE(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    ACCUMCL_CL_CASE(CL_INVALID_IMAGE_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_SAMPLER)
    ACCUMCL_CL_CASE(CL_INVALID_BINARY)
    ACCUMCL_CL_CASE(CL_INVALID_BUILD_OPTIONS)
    ACCUMCL_CL_CASE(CL_INVALID_PROGRAM)
    ACCUMCL_CL_CASE(CL_INVALID_PROGRAM_EXECUTABLE)
    ACCUMCL_CL_CASE(CL_INVALID_KERNEL_NAME)
    ACCUMCL_CL_CASE(CL_INVALID_KERNEL_DEFINITION)
    ACCUMCL_CL_CASE(CL_INVALID_KERNEL)
    ACCUMCL_CL_CASE(CL_INVALID_ARG_INDEX)
    ACCUMCL_CL_CASE(CL_INVALID_ARG_VALUE)
    ACCUMCL_CL_CASE(CL_INVALID_ARG_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_KERNEL_ARGS)
    ACCUMCL_CL_CASE(CL_INVALID_WORK_DIMENSION)
    ACCUMCL_CL_CASE(CL_INVALID_WORK_GROUP_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_WORK_ITEM_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_GLOBAL_OFFSET)
    ACCUMCL_CL_CASE(CL_INVALID_EVENT_WAIT_LIST)
    ACCUMCL_CL_CASE(CL_INVALID_EVENT)
    ACCUMCL_CL_CASE(CL_INVALID_OPERATION)
    ACCUMCL_CL_CASE(CL_INVALID_GL_OBJECT)
    ACCUMCL_CL_CASE(CL_INVALID_BUFFER_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_MIP_LEVEL)
    ACCUMCL_CL_CASE(CL_INVALID_GLOBAL_WORK_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_PROPERTY)
    ACCUMCL_CL_CASE(CL_INVALID_IMAGE_DESCRIPTOR)
    ACCUMCL_CL_CASE(CL_INVALID_COMPILER_OPTIONS)
    ACCUMCL_CL_CASE(CL_INVALID_LINKER_OPTIONS)
    ACCUMCL_CL_CASE(CL_INVALID_DEVICE_PARTITION_COUNT)
    ACCUMCL_CL_CASE(CL_INVALID_PIPE_SIZE)
    ACCUMCL_CL_CASE(CL_INVALID_DEVICE_QUEUE)
    ACCUMCL_CL_CASE(CL_INVALID_SPEC_ID)
    ACCUMCL_CL_CASE(CL_MAX_SIZE_RESTRICTION_EXCEEDED)
#undef ACCUMCL_CL_CASE
    case -1001:
      return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
      return "CL_UNKNOWN_ERROR(" + std::to_string(code) + ")";
  }
}

void check_cl(cl_int code, std::string_view call) {
  if (code != CL_SUCCESS)
    throw DeviceError(std::string(call) + " failed: " + cl_error_name(code));
}

void rethrow_cl(const cl::Error& e) {
  throw DeviceError(std::string(e.what()) + " failed: " + cl_error_name(e.err()));
}

namespace {

const char* kNoPlatform =
    "no OpenCL platform found: install one, e.g. `apt-get install pocl-opencl-icd` for the CPU";

std::vector<cl::Platform> platforms_or_throw() {
  std::vector<cl::Platform> platforms;
  cl_int err = CL_SUCCESS;
  try {
    err = cl::Platform::get(&platforms);
  } catch (const cl::Error& e) {
    err = e.err();
  }
  if (err == -1001 || platforms.empty()) throw DeviceError(kNoPlatform);
  check_cl(err, "clGetPlatformIDs");
  return platforms;
}

DeviceInfo describe(const cl::Platform& p, const cl::Device& d, int index) {
  DeviceInfo info;
  info.index = index;
  info.platform = p.getInfo<CL_PLATFORM_NAME>();
  info.platform_version = p.getInfo<CL_PLATFORM_VERSION>();
  info.name = d.getInfo<CL_DEVICE_NAME>();
  info.version = d.getInfo<CL_DEVICE_VERSION>();
  info.driver_version = d.getInfo<CL_DRIVER_VERSION>();
  info.type = d.getInfo<CL_DEVICE_TYPE>();
  info.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
  info.global_mem = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
  info.max_alloc = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
  info.max_work_group = d.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
  info.fp64 = d.getInfo<CL_DEVICE_DOUBLE_FP_CONFIG>() != 0;
  const std::string ext = d.getInfo<CL_DEVICE_EXTENSIONS>();
  info.fp16 = ext.find("cl_khr_fp16") != std::string::npos;
  // Strip the trailing NULs some drivers leave in strings.
  for (std::string* s : {&info.platform, &info.platform_version, &info.name, &info.version,
                         &info.driver_version})
    while (!s->empty() && s->back() == '\0') s->pop_back();
  return info;
}

struct Found {
  cl::Platform platform;
  cl::Device device;
  int index;
};

std::vector<Found> all_devices() {
  std::vector<Found> out;
  for (const cl::Platform& p : platforms_or_throw()) {
    std::vector<cl::Device> devs;
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &devs);
    } catch (const cl::Error& e) {
      if (e.err() == CL_DEVICE_NOT_FOUND) continue;
      rethrow_cl(e);
    }
    for (const cl::Device& d : devs) out.push_back({p, d, static_cast<int>(out.size())});
  }
  return out;
}

std::string build_log(const cl::Program& program, const cl::Device& device) {
  try {
    return program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device);
  } catch (const cl::Error&) {
    return "(no build log)";
  }
}

}  // namespace

std::string device_type_name(cl_device_type type) {
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  if (type & CL_DEVICE_TYPE_CUSTOM) return "custom";
  return "other";
}

std::vector<DeviceInfo> list_devices() {
  try {
    std::vector<DeviceInfo> out;
    for (const Found& f : all_devices()) out.push_back(describe(f.platform, f.device, f.index));
    return out;
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

std::string kernel_source(const std::string& name) {
  const auto& k = detail::embedded_kernels();
  auto it = k.find(name);
  // The record header lives with the host headers, not in the kernel folder:
  // it always comes from the embedded copy.
  if (const char* dir = std::getenv("ACCUMCL_KERNEL_DIR"); dir && *dir && name != "object_records.h") {
    const std::string path = std::string(dir) + "/" + name;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw DeviceError("ACCUMCL_KERNEL_DIR is set but " + path + " cannot be read");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  if (it == k.end()) throw DeviceError("no embedded kernel named " + name);
  return it->second;
}

std::vector<std::string> kernel_files_under(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& [name, text] : detail::embedded_kernels())
    if (name.rfind(folder + "/", 0) == 0) out.push_back(name);
  return out;
}

int device_from_environment() {
  const char* env = std::getenv("ACCUMCL_DEVICE");
  if (!env || !*env) return -1;
  // A count, as --device reads it.
  return static_cast<int>(parse_count("ACCUMCL_DEVICE", env, 0, INT_MAX, "a device index"));
}

namespace {

// "--device 3: only 2 device(s)", or the same for ACCUMCL_DEVICE=3.
[[noreturn]] void no_such_device(bool from_env, int index, std::size_t count) {
  throw InputError((from_env ? "ACCUMCL_DEVICE=" : "--device ") + std::to_string(index) + ": only " +
                   std::to_string(count) + " device(s); see `accumcl devices`");
}

}  // namespace

int default_device_index(const std::vector<DeviceInfo>& devices, bool use_environment) {
  if (devices.empty()) return -1;
  const int env = use_environment ? device_from_environment() : -1;
  if (env >= 0) {
    if (env >= static_cast<int>(devices.size())) no_such_device(true, env, devices.size());
    return env;
  }
  for (const DeviceInfo& d : devices)
    if (d.type & CL_DEVICE_TYPE_CPU) return d.index;
  return 0;
}

Device Device::open(int index) {
  const std::vector<Found> devs = all_devices();
  if (devs.empty()) throw DeviceError("no OpenCL device found on any platform");
  bool from_env = false;
  if (index < 0) {
    index = device_from_environment();
    from_env = index >= 0;
  }
  const Found* pick = nullptr;
  if (index >= 0) {
    if (index >= static_cast<int>(devs.size())) no_such_device(from_env, index, devs.size());
    pick = &devs[index];
  } else {
    for (const Found& f : devs)
      if (f.device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) {
        pick = &f;
        break;
      }
    if (!pick) pick = &devs.front();
  }
  auto impl = std::make_shared<Impl>();
  impl->info = describe(pick->platform, pick->device, pick->index);
  impl->device = pick->device;
  impl->context = cl::Context(pick->device);
  impl->queue = cl::CommandQueue(impl->context, pick->device, CL_QUEUE_PROFILING_ENABLE);
  return Device(std::move(impl));
}

cl::Program Device::build_source(const std::string& source, const std::string& options) const {
  cl::Program program;
  program = cl::Program(impl_->context, source);
  const std::string opts = "-cl-std=CL1.2 " + options;
  try {
    program.build(std::vector<cl::Device>{impl_->device}, opts.c_str());
  } catch (const cl::BuildError& e) {
    throw BuildError("OpenCL program build failed (options: " + opts + "):",
                     build_log(program, impl_->device));
  } catch (const cl::Error& e) {
    if (e.err() == CL_BUILD_PROGRAM_FAILURE)
      throw BuildError("OpenCL program build failed (options: " + opts + "):",
                       build_log(program, impl_->device));
    rethrow_cl(e);
  }
  return program;
}

// ---- the on-disk cache of built programs ---------------------------------------
// Building a program from source runs the OpenCL C compiler every time
// (PoCL caches only the kernels it compiles from the built program, not the
// front end). A built program's binary (CL_PROGRAM_BINARIES) is kept on disk
// under a key of everything that decides it, and later builds start from it.
// Anything wrong with the cache (no directory, unwritable, a corrupt or stale
// file, a binary the driver refuses) falls back to building from source,
// silently: the cache can only save time.

namespace {

using hash::fnv1a;
std::string hex64(std::uint64_t v) { return hash::hex16(v); }

constexpr std::string_view kCacheMagic = "accumcl program binary 1\n";

// What this process's programs came from (program_cache_counts()).
std::atomic<int> g_from_cache{0}, g_from_source{0}, g_stored{0}, g_passed_over{0};

// The little-endian integer of `n` bytes at `at` of `b`.
std::uint64_t little_endian(std::string_view b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n; i-- > 0;) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

// PoCL's program binaries hold lengths of their own, which
// clCreateProgramWithBinary follows without checking them against the
// binary's size: a binary cut short under a right checksum made every
// render read past its end (SIGSEGV inside PoCL). Its format 9 (PoCL 3.1),
// as PoCL writes it: "poclbin\0", the device id, u32 version, u32 kernel
// count, flags and the program's build hash (NUL-terminated at byte 76);
// at 77 the u64 size of the program.bc record that follows; then one record
// per kernel, each starting with its u64 size and the u64 size of the files
// at its end; a file is a u32 length and a name, a u32 length and its bytes.
// True when every record lies within the binary and they end where it
// does; binaries of other drivers and of other PoCL formats are left to the
// driver (true).
bool pocl_binary_fits(std::string_view b) {
  if (b.size() < 24 || b.substr(0, 8) != std::string_view("poclbin\0", 8)) return true;
  if (little_endian(b, 16, 4) != 9) return true;
  std::size_t at = 85;
  if (b.size() < at || b[76] != '\0') return false;
  // A file record from `at` (within `end`): its size, 0 when it does not fit.
  auto file = [&](std::size_t from, std::size_t end) -> std::size_t {
    std::size_t p = from;
    for (int part = 0; part < 2; ++part) {
      if (end - p < 4) return 0;
      const std::uint64_t n = little_endian(b, p, 4);
      p += 4;
      if (n > end - p) return 0;
      p += static_cast<std::size_t>(n);
    }
    return p - from;
  };
  const std::uint64_t bc = little_endian(b, 77, 8);
  if (bc > b.size() - at || file(at, b.size()) != bc) return false;
  at += static_cast<std::size_t>(bc);
  for (std::uint64_t k = 0, kernels = little_endian(b, 20, 4); k < kernels; ++k) {
    if (b.size() - at < 20) return false;
    const std::uint64_t size = little_endian(b, at, 8), files = little_endian(b, at + 8, 8);
    if (size > b.size() - at || size < 20 || files > size - 20) return false;
    const std::size_t end = at + static_cast<std::size_t>(size);
    for (std::size_t p = end - static_cast<std::size_t>(files); p < end;) {
      const std::size_t n = file(p, end);
      if (n == 0) return false;
      p += n;
    }
    at = end;
  }
  return at == b.size();
}

// The file of a program's binary: "<16 hex digits of the key>.clbin"; the
// file starts with kCacheMagic, the key, and the FNV-1a of the binary after it.
std::filesystem::path cache_file(const std::string& dir, std::uint64_t key) {
  return std::filesystem::path(dir) / (hex64(key) + ".clbin");
}

std::string read_cached_binary(const std::filesystem::path& file, std::uint64_t key) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t head = kCacheMagic.size() + 2 * 17;  // magic, key + '\n', checksum + '\n'
  if (data.size() <= head || data.compare(0, kCacheMagic.size(), kCacheMagic) != 0) return {};
  const std::string_view rest(data.data() + kCacheMagic.size(), data.size() - kCacheMagic.size());
  if (rest.substr(0, 17) != hex64(key) + "\n") return {};
  std::string binary = data.substr(head);
  if (rest.substr(17, 17) != hex64(fnv1a(binary)) + "\n") return {};
  return binary;
}

bool write_cached_binary(const std::filesystem::path& file, std::uint64_t key, const std::string& binary) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  // A temporary name of this process beside the file, renamed into place: a
  // reader sees the whole file or none.
  const std::filesystem::path tmp =
      file.parent_path() / ("." + file.filename().string() + "." + std::to_string(::getpid()) + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out << kCacheMagic << hex64(key) << '\n' << hex64(fnv1a(binary)) << '\n' << binary;
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (!ec) return true;
  std::filesystem::remove(tmp, ec);
  return false;
}

}  // namespace

std::string program_cache_dir() {
  if (const char* dir = std::getenv("ACCUMCL_CACHE_DIR")) return dir;  // empty: no cache
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/accumcl";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/accumcl";
  return {};
}

cl::Program Device::build_cached(const std::string& source, const std::string& options) const {
  const std::string dir = program_cache_dir();
  if (dir.empty()) return build_source(source, options);
  const DeviceInfo& d = impl_->info;
  std::uint64_t key = fnv1a(source);
  for (const std::string* part : {&options, &d.platform, &d.platform_version, &d.name, &d.version,
                                  &d.driver_version})
    key = fnv1a(*part, fnv1a(std::string_view("\0", 1), key));
  const std::filesystem::path file = cache_file(dir, key);
  if (const std::string binary = read_cached_binary(file, key); !binary.empty()) {
    if (pocl_binary_fits(binary)) {
      try {
        const cl::Program::Binaries bins{std::vector<unsigned char>(binary.begin(), binary.end())};
        std::vector<cl_int> status;
        cl::Program p(impl_->context, std::vector<cl::Device>{impl_->device}, bins, &status);
        const std::string opts = "-cl-std=CL1.2 " + options;
        if (status.size() == 1 && status.front() == CL_SUCCESS) {
          p.build(std::vector<cl::Device>{impl_->device}, opts.c_str());
          if (p.getBuildInfo<CL_PROGRAM_BUILD_STATUS>(impl_->device) == CL_BUILD_SUCCESS &&
              p.getInfo<CL_PROGRAM_NUM_KERNELS>() > 0) {
            ++g_from_cache;
            return p;
          }
        }
      } catch (...) {
        // A binary the driver does not take: build from source and replace it.
      }
    }
    ++g_passed_over;
  }
  cl::Program p = build_source(source, options);
  ++g_from_source;
  try {
    const auto bins = p.getInfo<CL_PROGRAM_BINARIES>();
    if (bins.size() == 1 && !bins.front().empty() &&
        write_cached_binary(file, key, std::string(bins.front().begin(), bins.front().end())))
      ++g_stored;
  } catch (...) {
  }
  return p;
}

ProgramCacheCounts program_cache_counts() {
  return {g_from_cache.load(), g_from_source.load(), g_stored.load(), g_passed_over.load()};
}

cl::Program Device::program(const std::vector<std::string>& kernel_files,
                            const std::string& options) const {
  std::string key;
  for (const std::string& f : kernel_files) key += f + ";";
  key += "|" + options;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (auto it = impl_->programs.find(key); it != impl_->programs.end()) return it->second;
  }
  std::string source;
  for (const std::string& f : kernel_files) source += kernel_source(f) + "\n";
  cl::Program p = build_cached(source, options);
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->programs.emplace(key, p);
  return p;
}

}  // namespace accumcl

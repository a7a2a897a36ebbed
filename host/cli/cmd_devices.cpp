// accumcl devices: every OpenCL platform and device, as --device numbers them.
#include "command.hpp"

#include "accumcl/device.hpp"

#include <cstdio>
#include <iostream>

namespace accumcl::cli {
namespace {

std::string mib(std::uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

Subcommand setup(CLI::App& root) {
  CLI::App* app = root.add_subcommand("devices", "List OpenCL platforms and devices");
  return {app, [] {
            const std::vector<DeviceInfo> devices = list_devices();
            int default_index = -1;
            for (const DeviceInfo& d : devices)
              if (d.type & CL_DEVICE_TYPE_CPU) {
                default_index = d.index;
                break;
              }
            if (default_index < 0 && !devices.empty()) default_index = 0;
            std::string platform;
            for (const DeviceInfo& d : devices) {
              if (d.platform != platform) {
                platform = d.platform;
                std::cout << "platform: " << d.platform << " (" << d.platform_version << ")\n";
              }
              std::cout << "  [" << d.index << "]" << (d.index == default_index ? "* " : "  ")
                        << d.name << "\n"
                        << "      type " << device_type_name(d.type) << ", " << d.version
                        << ", driver " << d.driver_version << "\n"
                        << "      compute units " << d.compute_units << ", global memory "
                        << mib(d.global_mem) << ", max allocation " << mib(d.max_alloc)
                        << ", fp64 " << (d.fp64 ? "yes" : "no") << ", fp16 "
                        << (d.fp16 ? "yes" : "no") << "\n";
            }
            std::cout << "* default device (override with --device N or ACCUMCL_DEVICE=N)\n";
            return 0;
          }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(0, setup);
}  // namespace accumcl::cli

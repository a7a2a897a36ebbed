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
            // The device the other commands take without --device; a bad
            // ACCUMCL_DEVICE, which they refuse, is a warning here (the list
            // is what helps to fix it).
            int default_index = -1;
            try {
              default_index = default_device_index(devices);
            } catch (const InputError& e) {
              warn(std::string(e.what()) + "; commands without --device will refuse it");
              default_index = default_device_index(devices, false);
            }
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

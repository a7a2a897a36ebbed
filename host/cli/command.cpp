// The subcommand registry and the note/warning lines of command.hpp, apart
// from main() so that other programs (the fuzz targets) can link a
// subcommand's file.
#include "command.hpp"

#include "accumcl/device.hpp"

#include <iostream>

namespace accumcl::cli {

std::vector<std::pair<int, SubcommandSetup>>& subcommand_registry() {
  static std::vector<std::pair<int, SubcommandSetup>> registry;
  return registry;
}

bool register_subcommand(int order, SubcommandSetup setup) {
  subcommand_registry().emplace_back(order, std::move(setup));
  return true;
}

bool g_prints_once = true;

void note(const std::string& message) {
  if (g_prints_once) std::cerr << "accumcl: note: " << message << "\n";
}
void warn(const std::string& message) {
  if (g_prints_once) std::cerr << "accumcl: warning: " << message << "\n";
}

namespace {
std::string first_line(const std::string& s) {
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}
}  // namespace

int failure_status(const std::exception_ptr& failure, std::string& line) {
  try {
    std::rethrow_exception(failure);
  } catch (const InputError& e) {
    line = "accumcl: " + first_line(e.what());
    return 2;
  } catch (const BuildError& e) {
    line = std::string("accumcl: ") + e.what();
    return 1;
  } catch (const DeviceError& e) {
    line = "accumcl: " + first_line(e.what());
    return 1;
  } catch (const cl::Error& e) {
    // The one place an OpenCL failure becomes a message (accumcl/error.hpp).
    line = std::string("accumcl: ") + e.what() + " failed: " + cl_error_name(e.err());
    return 1;
  } catch (const std::bad_alloc&) {
    line = "accumcl: out of memory";
    return 1;
  } catch (const Exit& e) {
    line.clear();
    return e.status;
  } catch (const std::exception& e) {
    line = "accumcl: " + first_line(e.what());
    return 1;
  }
}

}  // namespace accumcl::cli

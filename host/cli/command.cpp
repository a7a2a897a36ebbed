// The subcommand registry and the note/warning lines of command.hpp, apart
// from main() so that other programs (the fuzz targets) can link a
// subcommand's file.
#include "command.hpp"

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

void note(const std::string& message) { std::cerr << "accumcl: note: " << message << "\n"; }
void warn(const std::string& message) { std::cerr << "accumcl: warning: " << message << "\n"; }

}  // namespace accumcl::cli

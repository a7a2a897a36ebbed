// Error types shared by the library and the command.
//
// InputError: the user gave something wrong (a bad filter spec, a missing
// file, a malformed scene); the command prints it and exits 2.
// DeviceError: the OpenCL layer failed (no platform, a build failure, an
// out-of-resources error); the command prints it and exits 1.
// IoError: a write or other runtime failure outside OpenCL; exit 1.
#pragma once

#include <stdexcept>
#include <string>

namespace accumcl {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A program that failed to build; what() holds the compiler's log.
class BuildError : public DeviceError {
 public:
  BuildError(const std::string& message, std::string log)
      : DeviceError(message + "\n" + log), log_(std::move(log)) {}
  const std::string& log() const { return log_; }

 private:
  std::string log_;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace accumcl

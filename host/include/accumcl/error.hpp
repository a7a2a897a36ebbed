// Error types shared by the library and the command.
//
// InputError: the user gave something wrong (a bad filter spec, a missing
// file, a malformed scene); the command prints it and exits 2.
// DeviceError: the OpenCL layer failed (no platform, a build failure, an
// out-of-resources error); the command prints it and exits 1.
// IoError: a write or other runtime failure outside OpenCL; exit 1.
//
// OpenCL failures inside the library propagate as the C++ bindings' cl::Error
// (what() names the call, err() the code): nothing between a call and its
// caller translates them. They are turned into words once, where they leave
// for a person: the command's one handler (host/cli/main.cpp) prints
// "<call> failed: CL_OUT_OF_RESOURCES" and exits 1; a program of the
// library's own can do the same with rethrow_cl below. The device layer's
// own failures (no platform, a build failure) are DeviceError from the start.
#pragma once

#include <stdexcept>
#include <string>

namespace cl {
class Error;
}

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

// Turns a cl::Error into a DeviceError("<call> failed: CL_NAME").
[[noreturn]] void rethrow_cl(const cl::Error& e);

// A user's value as a message repeats it: as given up to `max` characters,
// else its first max - 8 and "... (N characters)", so that a 300-digit
// number leaves the message one readable line.
inline std::string echo(const std::string& text, std::size_t max = 40) {
  if (text.size() <= max) return text;
  return text.substr(0, max - 8) + "... (" + std::to_string(text.size()) + " characters)";
}

}  // namespace accumcl

// One OpenCL device, context, queue and program cache per test process:
// PoCL compiles each program once, every test of the suite reuses it.
// The device comes from $ACCUMCL_DEVICE, else the first CPU device (PoCL).
#pragma once

#include "accumcl/device.hpp"

#include <gtest/gtest.h>

namespace accumcl::testing {

inline Device& shared_device() {
  static Device device = Device::open();
  return device;
}

class DeviceTest : public ::testing::Test {
 protected:
  Device& device() { return shared_device(); }
};

}  // namespace accumcl::testing

# Thin wrapper: `make demo` and `make test` each install what is missing,
# configure, build, and then run the demo or the test suite.
PRESET ?= default
JOBS   ?= $(shell nproc 2>/dev/null || echo 2)

# Debian 12 packages, by name.
DEPS = cmake g++ make pkg-config \
       pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo \
       libopenimageio-dev openimageio-tools \
       libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev librandom123-dev \
       zlib1g-dev libboost-dev libosmesa6-dev ffmpeg python3 python3-numpy python3-matplotlib \
       clang-14 libfuzzer-14-dev libopenmpi-dev openmpi-bin \
       libtinygltf-dev libtinyobjloader-dev libspng-dev pybind11-dev python3-dev python3-venv python3-pytest

# `make fuzz`: every libFuzzer target of tests/fuzz/ for FUZZ_SECONDS each,
# built with clang-14 in build-fuzz/ (docs/sanitizers.md); FUZZ_TARGETS picks
# some ("fuzz_scene fuzz_rate"), default all.
FUZZ_SECONDS ?= 30
FUZZ_TARGETS ?=
FUZZ_DIR     ?= build-fuzz

.PHONY: all deps configure build test demo bench study fuzz clean

all: build

deps:
	@missing=""; \
	for p in $(DEPS); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  $$SUDO apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q --no-install-recommends $$missing; \
	else \
	  echo "make deps: all Debian packages present"; \
	fi

configure: deps
	cmake --preset $(PRESET)

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

# After ctest, the Python package's pytest suite (tests/python/, docs/python.md)
# with Debian's interpreter, where the preset builds the package (the default
# preset does: ACCUMCL_PYTHON=ON; the asan one does not, a module with ASan needs
# the runtime preloaded into Python). ACCUMCL_PIP_TEST=1 adds the test that
# `pip install .` works in a fresh virtual environment (minutes; .ci/run sets it).
PYTHON     ?= /usr/bin/python3
BUILD_DIR_default = build
test: build
	ctest --preset $(PRESET) -j $(JOBS)
	@if [ -n "$(BUILD_DIR_$(PRESET))" ] && [ -d "$(BUILD_DIR_$(PRESET))/python/accumcl" ]; then \
	  echo "make test: the Python suite (tests/python/)"; \
	  ACCUMCL_BUILD_DIR=$(BUILD_DIR_$(PRESET)) $(PYTHON) -m pytest -q tests/python; \
	else \
	  echo "make test: preset $(PRESET) builds no Python package: tests/python/ not run"; \
	fi

demo: build
	./examples/demo.sh build

# The speed-accuracy study of docs/results.md (about 10 minutes on 2 cores).
study: build
	./examples/study.sh build

bench: build
	./tests/bench/run_benchmarks.sh build

# The libFuzzer build: clang-14, ASan + UBSan + fuzzer coverage everywhere,
# no tests or benchmarks, only the fuzz targets built.
fuzz: deps
	CC=clang-14 CXX=clang++-14 cmake -S . -B $(FUZZ_DIR) -DACCUMCL_FUZZ=ON \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
	  -DACCUMCL_BUILD_TESTS=OFF -DACCUMCL_BUILD_BENCHMARKS=OFF
	cmake --build $(FUZZ_DIR) --target fuzz_targets -j $(JOBS)
	./tests/fuzz/run_fuzzers.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

clean:
	rm -rf build build-asan build-fuzz build-wheel

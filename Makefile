# dragdem: the two set-up commands of the README, and a few conveniences.
#   make demo   install missing Debian packages, build (Release), run examples/demo.toml
#   make test   install missing Debian packages, build, run the whole test suite
#   make test-asan  the test suite under AddressSanitizer + UndefinedBehaviorSanitizer (the Python
#               module's tests too, Python loading the ASan runtime: python/CMakeLists.txt)
#   make check  what CI runs (.ci/run): make test, then make test-asan
#   make bench  build and run the benchmark of the reference system
#   make python install missing Debian packages, build the Python module dragdem
#               (then: PYTHONPATH=build/release/python python3 -c "import dragdem")
JOBS ?= $(shell nproc)
SUDO := $(shell [ "$$(id -u)" -eq 0 ] || echo sudo)
# Everything the build, the tests and the tools need, from Debian only.
DEBS := cmake make g++ pkg-config libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev \
        zlib1g-dev libsqlite3-dev libcairo2-dev libgtest-dev libbenchmark-dev python3 python3-matplotlib python3-meshio \
        python3-dev pybind11-dev python3-numpy python3-pandas python3-pytest

.PHONY: deps build demo test test-asan check bench python clean

deps:
	@missing=$$(for p in $(DEBS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "make: installing missing Debian packages:" $$missing; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

demo: build
	./build/release/dragdem run examples/demo.toml

# The test presets set OMP_WAIT_POLICY=passive: ctest runs two threaded
# tests at once on CI's two cores, and spinning OpenMP threads then slowed
# them 3 to 10 times (CMakePresets.json).
test: build
	ctest --preset release -j $(JOBS)

# The suite under AddressSanitizer + UndefinedBehaviorSanitizer (build/asan),
# the Python module built with them and its pytest suite run by Python.Module.
test-asan: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# The release suite, then the sanitizer suite (one after the other, also under make -j).
check:
	$(MAKE) test
	$(MAKE) test-asan

# The Python module alone (build/release/python/dragdem); `make build` builds it too.
# ON explicitly: a configure run before pybind11 was installed cached it OFF.
python: deps
	cmake --preset release -DDRAGDEM_BUILD_PYTHON=ON >/dev/null
	cmake --build --preset release -j $(JOBS) --target dragdem_python

bench: build
	./build/release/bench/bench_reference

clean:
	rm -rf build

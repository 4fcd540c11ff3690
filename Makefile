# hcsl: the two commands of the README, and a few helpers.
#   make demo   - install what is missing, build, run the thesis experiments end to end (out/demo)
#   make test   - install what is missing, build, run every test (ctest)
#   make asan-tests - ASan + UBSan build (build-asan/) of the core, scene and recon tests, run
#   make fuzz   - the libFuzzer targets (clang) in build-fuzz/; run them: tools/run-fuzzers.sh S
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build demo test bench asan asan-tests fuzz-deps fuzz clean format

all: build

deps:
	@tools/install-deps.sh

$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)

configure: $(BUILD)/build.ninja

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	tools/demo.sh $(BUILD)/bin/hcsl out/demo

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/bin/twin_bench scenes/thesis/bw-two-planes-128.json
	$(BUILD)/bin/recon_bench scenes/thesis/bw-two-planes-128.json

# AddressSanitizer + UndefinedBehaviorSanitizer build and tests, in build-asan/.
asan: deps
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHCSL_SANITIZE=ON -DHCSL_BUILD_BENCH=OFF
	cmake --build build-asan -j $(JOBS)
	cd build-asan && UBSAN_OPTIONS=halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j $(JOBS)

# The same sanitizer build, only the core, scene and recon test executables (CI's sanitizer step).
ASAN_TESTS ?= test_core test_scene test_recon
asan-tests: deps
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHCSL_SANITIZE=ON -DHCSL_BUILD_BENCH=OFF $(ASAN_CMAKE_FLAGS)
	cmake --build build-asan -j $(JOBS) --target $(ASAN_TESTS)
	cd build-asan/tests && for t in $(ASAN_TESTS); do \
	  echo "asan-tests: $$t"; \
	  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 ./$$t --no-intro || exit 1; \
	done

# libFuzzer targets (tests/fuzz/, clang with ASan + UBSan) in build-fuzz/bin/fuzz_*.
FUZZ_BUILD ?= build-fuzz
fuzz-deps:
	@tools/install-deps.sh --fuzz

fuzz: fuzz-deps
	cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DHCSL_FUZZ=ON $(FUZZ_CMAKE_FLAGS)
	cmake --build $(FUZZ_BUILD) -j $(JOBS)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	rm -rf $(BUILD) build-asan $(FUZZ_BUILD) out

# The README's two commands. Both install what is missing (scripts/install-deps.sh), then
# configure and build in Release under build/ (ccache makes rebuilds cheap).
#   make reproduce   run every experiment: results/ gets the tables and meshes
#   make test        build everything and run every test through ctest
#   make notebooks   execute notebooks/ with the Python module into notebooks-export/
#   make fuzz        clang-14 libFuzzer build (build-fuzz/), each target FUZZ_SECONDS seconds
#   make sanitize    GCC ASan+UBSan build of everything (build-sanitize/), the whole ctest suite
#   make tsan        GCC ThreadSanitizer build (build-tsan/), the threaded tests
BUILD ?= build
JOBS ?= $(shell nproc)
# CI (CI=true) treats warnings in project code as errors.
WERROR := $(if $(filter true 1,$(CI)),ON,OFF)

.PHONY: all deps configure build test reproduce bench notebooks format clean fuzz fuzz-build sanitize tsan

all: build

deps:
	scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DWORKSPAN_WERROR=$(WERROR)

build: configure
	cmake --build $(BUILD) --parallel $(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure --parallel $(JOBS)

reproduce: build
	$(BUILD)/bin/workspan reproduce --out results

bench: configure
	scripts/install-deps.sh --bench
	cmake --build $(BUILD) --parallel $(JOBS)
	$(BUILD)/bin/workspan bench --out results/bench

notebooks: build
	scripts/install-deps.sh --notebooks
	scripts/notebooks.sh $(BUILD)

format:
	git ls-files '*.cpp' '*.h' | xargs clang-format -i

# Fuzzing (tests/fuzz/README.md): every target for FUZZ_SECONDS seconds, one after the other
# (FUZZ_TARGETS picks some), new corpus entries and crash artifacts under FUZZ_OUT (outside the
# source tree); a summary line per target: executions, coverage, crashes.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_OUT ?= $(FUZZ_BUILD)/fuzz-out
FUZZ_TARGETS ?=
FUZZ_JOBS ?= $(JOBS)

fuzz-build: deps
	scripts/install-deps.sh --fuzz
	CC=clang-14 CXX=clang++-14 cmake -S . -B $(FUZZ_BUILD) -G Ninja -DWORKSPAN_FUZZ=ON \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
	  -DWORKSPAN_BUILD_TESTS=OFF -DWORKSPAN_BUILD_BENCH=OFF -DWORKSPAN_PYTHON=OFF
	cmake --build $(FUZZ_BUILD) --target fuzz_targets --parallel $(FUZZ_JOBS)

fuzz: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_OUT) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# GCC sanitizer builds, each in its own folder; not part of .ci/run (a full ASan build and test
# run takes long on 2 cores). tsan builds one test binary of the stages with threaded code
# (tests/CMakeLists.txt, workspan_tests_threads: no CGAL geometry to compile) and runs its tests
# but those that start the workspan program ([cli], [experiments]: it is not built there), with
# tests/tsan.supp for the libraries built without ThreadSanitizer (OpenBLAS, CHOLMOD, libgomp).
SANITIZE_BUILD ?= build-sanitize
TSAN_BUILD ?= build-tsan
ASAN_OPTIONS_SANITIZE ?= detect_leaks=1

sanitize: deps
	cmake -S . -B $(SANITIZE_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DWORKSPAN_SANITIZE=address,undefined -DWORKSPAN_BUILD_BENCH=OFF -DWORKSPAN_PYTHON=OFF
	cmake --build $(SANITIZE_BUILD) --parallel $(JOBS)
	ASAN_OPTIONS=$(ASAN_OPTIONS_SANITIZE) UBSAN_OPTIONS=print_stacktrace=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/fuzz/lsan.supp \
	  ctest --test-dir $(SANITIZE_BUILD) --output-on-failure --parallel $(JOBS)

tsan: deps
	cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DWORKSPAN_SANITIZE=thread -DWORKSPAN_BUILD_BENCH=OFF -DWORKSPAN_PYTHON=OFF
	cmake --build $(TSAN_BUILD) --parallel $(JOBS) --target workspan_tests_threads
	TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$(CURDIR)/tests/tsan.supp" \
	  $(TSAN_BUILD)/tests/workspan_tests_threads "~[cli]~[experiments]"

clean:
	rm -rf $(BUILD)

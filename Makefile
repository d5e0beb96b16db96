# objrec: the two commands of the README, plus benchmarks and formatting.
# Every target installs missing Debian packages and (re)builds as needed.

BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
OBJREC := $(BUILD_DIR)/src/objrec/cli/objrec

FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60

.PHONY: all deps configure build test demo bench fuzz fuzz-build format format-check install clean

all: build

deps:
	@echo "==> checking Debian packages (scripts/install-deps.sh)"
	@bash scripts/install-deps.sh

configure: deps
	@if [ ! -f $(BUILD_DIR)/build.ninja ]; then \
	  echo "==> configuring $(BUILD_DIR) ($(BUILD_TYPE), Ninja, ccache)"; \
	  cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_ARGS); \
	fi

build: configure
	@echo "==> building"
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@echo "==> running the tests"
	@ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS) --timeout 600

demo: build
	@echo "==> objrec demo (built-in synthetic scenes, output in $(BUILD_DIR)/demo)"
	@$(OBJREC) demo --out $(BUILD_DIR)/demo

bench: build
	@echo "==> benchmarks (bench/run.sh; results go to bench/results.md by hand)"
	@bash bench/run.sh $(BUILD_DIR)

# libFuzzer harnesses (fuzz/) in their own clang + ASan + UBSan build; each
# runs for FUZZ_SECONDS (FUZZ=fuzz_pcd for one of them).
fuzz-build: deps
	@if [ ! -f $(FUZZ_DIR)/build.ninja ]; then \
	  echo "==> configuring $(FUZZ_DIR) (clang, libFuzzer, ASan, UBSan)"; \
	  cmake -S . -B $(FUZZ_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DOBJREC_FUZZ=ON \
	    -DOBJREC_BUILD_TESTS=OFF -DOBJREC_BUILD_BENCHMARKS=OFF -DBUILD_SHARED_LIBS=OFF -DOBJREC_WITH_ROS=OFF; \
	fi
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzzers

fuzz: fuzz-build
	@echo "==> fuzzing, $(FUZZ_SECONDS) s per harness"
	@bash scripts/fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ)

install: build
	@cmake --install $(BUILD_DIR) $(if $(PREFIX),--prefix $(PREFIX),)

format:
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

format-check:
	@git ls-files '*.h' '*.cc' | xargs clang-format --dry-run -Werror

clean:
	@rm -rf $(BUILD_DIR)

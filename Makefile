# SPDX-License-Identifier: BSD-3-Clause
# Entry points for newcomers: `make demo` and `make test` set everything up themselves.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=
CTEST_ARGS ?=
XVFB = xvfb-run -a -s "-screen 0 1280x1024x24"

.PHONY: all deps configure build demo test format format-check bench clean

all: build

deps:
	@./scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	@$(MAKE) --no-print-directory deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

configure: $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

demo: deps build
	@./scripts/demo.sh $(BUILD)

test: deps build
	cd $(BUILD) && $(XVFB) ctest --output-on-failure -j $(JOBS) --timeout 900 $(CTEST_ARGS)

bench: deps build
	$(BUILD)/bin/roomscan_bench

format: configure
	cmake --build $(BUILD) --target format

format-check: configure
	cmake --build $(BUILD) --target format-check

clean:
	rm -rf $(BUILD)

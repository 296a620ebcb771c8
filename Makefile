# Entry points for people; CMake does the real work. See README.md.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: demo test build deps clean bench

deps:
	@bash scripts/install-deps.sh

$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# the demo needs the program only; `make test` builds the rest (tests, benchmarks)
demo: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS) --target rubble
	$(BUILD)/bin/rubble demo

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	bash bench/run_beds.sh

clean:
	rm -rf $(BUILD)

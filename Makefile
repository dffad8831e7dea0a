# The README's two commands. Both install what is missing (scripts/install-deps.sh), then
# configure and build in Release under build/ (ccache makes rebuilds cheap).
#   make reproduce   run every experiment: results/ gets the tables and meshes
#   make test        build everything and run every test through ctest
#   make notebooks   execute notebooks/ with the Python module into notebooks-export/
BUILD ?= build
JOBS ?= $(shell nproc)
# CI (CI=true) treats warnings in project code as errors.
WERROR := $(if $(filter true 1,$(CI)),ON,OFF)

.PHONY: all deps configure build test reproduce bench notebooks format clean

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

clean:
	rm -rf $(BUILD)

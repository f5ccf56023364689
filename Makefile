# burnish: front end over CMake (as neovim's Makefile is). Every target sets
# up the Debian dependencies first (scripts/setup-deps.sh, idempotent).
#
#   make demo    set up, build (release) and run the demo
#   make test    set up, build with ASan + UBSan and -Werror, run ctest
#   make bench   set up, build (release) and run every benchmark (tests/bench)
#   make clean   remove build/

BUILD      ?= build
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_GEN  ?= Ninja
TEST_DIR   := $(BUILD)/test
REL_DIR    := $(BUILD)/release
BURNISH    := $(REL_DIR)/cli/burnish

.PHONY: all deps demo test bench build-test build-release clean

all: build-release

deps:
	@BURNISH_DEPS_QUIET=1 scripts/setup-deps.sh

build-release: deps
	@cmake -S . -B $(REL_DIR) -G $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release -DBN_TESTS=ON >/dev/null
	@cmake --build $(REL_DIR) -j $(JOBS)

build-test: deps
	@cmake -S . -B $(TEST_DIR) -G $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Debug -DBN_SANITIZE=ON -DBN_WERROR=ON >/dev/null
	@cmake --build $(TEST_DIR) -j $(JOBS)

test: build-test
	@cd $(TEST_DIR) && ctest --output-on-failure -j $(JOBS)

DEMO       := $(BUILD)/demo

demo: build-release
	@mkdir -p $(DEMO)
	@$(BURNISH) metals
	@echo
	@$(BURNISH) bench fresnel --plot $(DEMO)/fresnel.png --csv $(DEMO)/fresnel.csv --evals 1000000 --runs 3 >/dev/null
	@echo "demo: Fresnel error/cost plot: $(DEMO)/fresnel.png"
	@echo
	@$(BURNISH) bake samples/cornell/cornell_sphere.gltf -o $(DEMO)/cornell_baked.gltf --metal silver=Ag \
	    -r $(DEMO)/cornell_report.json
	@$(BURNISH) validate $(DEMO)/cornell_baked.gltf
	@echo
	@echo
	@$(BURNISH) render $(DEMO)/cornell_baked.gltf -o $(DEMO)/cornell.png --size 512x512 --frames 5
	@$(BURNISH) render $(DEMO)/cornell_baked.gltf -o $(DEMO)/cornell.exr --size 512x512 -q
	@echo
	@echo "demo: baked level $(DEMO)/cornell_baked.gltf (report $(DEMO)/cornell_report.json)"
	@echo "demo: headless render (OSMesa) $(DEMO)/cornell.png (linear radiance: $(DEMO)/cornell.exr)"

bench: build-release
	@tests/bench/run.sh $(REL_DIR)

clean:
	rm -rf $(BUILD)

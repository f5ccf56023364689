# burnish: front end over CMake (as neovim's Makefile is). Every target sets
# up the Debian dependencies first (scripts/setup-deps.sh, idempotent).
#
#   make demo    set up, build (release) and run the demo
#   make test    set up, build with ASan + UBSan and -Werror, run ctest
#   make bench   set up, build (release) and run every benchmark (tests/bench)
#   make fuzz    set up, build the libFuzzer targets (clang) and run each for FUZZ_TIME s
#   make clean   remove build/

BUILD      ?= build
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_GEN  ?= Ninja
TEST_DIR   := $(BUILD)/test
REL_DIR    := $(BUILD)/release
BURNISH    := $(REL_DIR)/cli/burnish

.PHONY: all deps demo test bench fuzz build-test build-release clean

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
	@$(BURNISH) bake samples/cornell/cornell_sphere.gltf -o $(DEMO)/cornell_baked.gltf --metal silver=Ag --static-gi \
	    -r $(DEMO)/cornell_report.json
	@$(BURNISH) validate $(DEMO)/cornell_baked.gltf
	@echo
	@echo
	@$(BURNISH) render $(DEMO)/cornell_baked.gltf -o $(DEMO)/cornell.png --size 512x512 --frames 1
	@$(BURNISH) render $(DEMO)/cornell_baked.gltf -o $(DEMO)/cornell.exr --size 512x512 -q
	@$(BURNISH) render $(DEMO)/cornell_baked.gltf -o $(DEMO)/cornell_sphere.png --size 512x512 \
	    --look-at 2.5,3.0,1.0,1.5,2.4,3.6 --yfov 40 -q
	@echo
	@echo "demo: baked level $(DEMO)/cornell_baked.gltf (report $(DEMO)/cornell_report.json)"
	@echo "demo: headless render (OSMesa) $(DEMO)/cornell.png (linear radiance: $(DEMO)/cornell.exr;"
	@echo "      the sphere close up: $(DEMO)/cornell_sphere.png)"

bench: build-release
	@$(BURNISH) bench all

# libFuzzer targets (tests/fuzz): JSON -> extension model -> validator, and the
# EXR reader. Each runs FUZZ_TIME seconds on a corpus under build/fuzz-corpus
# (seeded from the validator fixtures, the spec examples and generated EXR
# chains; kept between runs). Crashes are written to build/fuzz-crashes/.
FUZZ_DIR   := $(BUILD)/fuzz
FUZZ_TIME  ?= 60
FUZZ_CORP  := $(BUILD)/fuzz-corpus

fuzz: deps
	@CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -G $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DBN_FUZZ=ON -DBN_SANITIZE=OFF -DBN_TESTS=ON >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_validate fuzz_exr make_exr_seeds
	@mkdir -p $(FUZZ_CORP)/validate $(FUZZ_CORP)/exr $(BUILD)/fuzz-crashes
	@cp -n tests/validator/*.gltf spec/BURNISH_metals/examples/*.gltf $(FUZZ_CORP)/validate/ 2>/dev/null || true
	@$(FUZZ_DIR)/tests/fuzz/make_exr_seeds $(FUZZ_CORP)/exr >/dev/null
	$(FUZZ_DIR)/tests/fuzz/fuzz_validate -dict=tests/fuzz/gltf.dict -max_total_time=$(FUZZ_TIME) \
	    -artifact_prefix=$(BUILD)/fuzz-crashes/validate- $(FUZZ_CORP)/validate
	$(FUZZ_DIR)/tests/fuzz/fuzz_exr -dict=tests/fuzz/exr.dict -max_total_time=$(FUZZ_TIME) \
	    -artifact_prefix=$(BUILD)/fuzz-crashes/exr- $(FUZZ_CORP)/exr

clean:
	rm -rf $(BUILD)

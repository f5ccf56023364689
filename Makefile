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

# libFuzzer targets (tests/fuzz): fuzz_validate (JSON -> extension model ->
# validator), fuzz_exr (the EXR readers), fuzz_load (the whole load path:
# .gltf/.glb -> tinygltf + the shim -> views -> BURNISH_metals -> every
# accessor read as bake and render read them) and fuzz_options (every
# command's option parser). Each runs FUZZ_TIME seconds (default 60) on a
# corpus under build/fuzz-corpus/<target> kept between runs, seeded by
# tests/fuzz/make_seeds.py (validator fixtures, spec examples, samples, the
# small models of ../shared/data/corpus, the hostile suite written by
# run_hostile.py --write-only, the CLI's option tables) and make_exr_seeds.
# Crashes go to build/fuzz-crashes/<target>-*; a summary per target
# (executions, execs/s, corpus size, crashes) is printed at the end and
# written to build/fuzz-crashes/summary.txt. One target:
#   make fuzz FUZZ_TARGETS=fuzz_load FUZZ_TIME=1800
# A found crash becomes tests/fuzz/regressions/<name>/ (tests/README.md).
FUZZ_DIR     := $(BUILD)/fuzz
FUZZ_TIME    ?= 60
FUZZ_CORP    := $(BUILD)/fuzz-corpus
FUZZ_CRASH   := $(BUILD)/fuzz-crashes
FUZZ_TARGETS ?= fuzz_validate fuzz_exr fuzz_load fuzz_options
# FUZZ_PARALLEL=1 runs the targets at the same time (each still FUZZ_TIME s of wall clock);
# FUZZ_NICE="nice -n 19" leaves the machine to other work.
FUZZ_PARALLEL ?= 0
FUZZ_NICE    ?=
FUZZ_SHARED  ?= $(abspath ..)/shared/data/corpus
# libFuzzer flags of every run: a run past 20 s on one input or 2 GiB is a
# finding; the printing of the commands (fuzz_options) is closed.
FUZZ_FLAGS   ?= -timeout=20 -rss_limit_mb=2048 -print_final_stats=1
FUZZ_ARGS_fuzz_validate := -dict=tests/fuzz/gltf.dict -max_len=262144
FUZZ_ARGS_fuzz_load     := -dict=tests/fuzz/gltf.dict -max_len=262144
FUZZ_ARGS_fuzz_exr      := -dict=tests/fuzz/exr.dict
FUZZ_ARGS_fuzz_options  := -dict=$(FUZZ_CORP)/options.dict -max_len=512 -close_fd_mask=3

fuzz: deps
	@CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -G $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DBN_FUZZ=ON -DBN_SANITIZE=OFF -DBN_TESTS=ON >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(FUZZ_TARGETS) make_exr_seeds
	@mkdir -p $(FUZZ_CORP)/validate $(FUZZ_CORP)/exr $(FUZZ_CORP)/load $(FUZZ_CORP)/options $(FUZZ_CRASH)
	@python3 tests/hostile/run_hostile.py --write-only --out $(FUZZ_CORP)/.hostile >/dev/null 2>&1 || \
	    echo "fuzz: the hostile suite's cases could not be written (seeds without them)"
	@python3 tests/fuzz/make_seeds.py --out $(FUZZ_CORP) --shared-corpus $(FUZZ_SHARED) --hostile $(FUZZ_CORP)/.hostile
	@$(FUZZ_DIR)/tests/fuzz/make_exr_seeds $(FUZZ_CORP)/exr >/dev/null
	@rm -f $(FUZZ_CRASH)/summary.txt
	@for t in $(FUZZ_TARGETS); do \
	    case $$t in fuzz_validate) a="$(FUZZ_ARGS_fuzz_validate)";; fuzz_load) a="$(FUZZ_ARGS_fuzz_load)";; \
	      fuzz_exr) a="$(FUZZ_ARGS_fuzz_exr)";; fuzz_options) a="$(FUZZ_ARGS_fuzz_options)";; *) a="";; esac; \
	    c=$${t#fuzz_}; \
	    echo "fuzz: $$t for $(FUZZ_TIME) s (log $(FUZZ_CRASH)/$$t.log)"; \
	    run() { $(FUZZ_NICE) $(FUZZ_DIR)/tests/fuzz/$$t $$a $(FUZZ_FLAGS) -max_total_time=$(FUZZ_TIME) \
	      -artifact_prefix=$(FUZZ_CRASH)/$$c- $(FUZZ_CORP)/$$c > $(FUZZ_CRASH)/$$t.log 2>&1; \
	      echo $$? > $(FUZZ_CRASH)/$$t.rc; }; \
	    if [ "$(FUZZ_PARALLEL)" = 1 ]; then run & else run; fi; \
	 done; wait
	@for t in $(FUZZ_TARGETS); do c=$${t#fuzz_}; \
	    python3 tests/fuzz/fuzz_summary.py $$t $$(cat $(FUZZ_CRASH)/$$t.rc) $(FUZZ_CRASH)/$$t.log $(FUZZ_CORP)/$$c \
	      $(FUZZ_CRASH)/$$c- | tee -a $(FUZZ_CRASH)/summary.txt; \
	done
	@python3 tests/fuzz/fuzz_summary.py --check $(FUZZ_CRASH)/summary.txt

clean:
	rm -rf $(BUILD)

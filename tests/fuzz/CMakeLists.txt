# libFuzzer targets, built only with BN_FUZZ=ON (configure with CC=clang):
# fuzz_validate, fuzz_exr, fuzz_load, fuzz_options. `make fuzz` builds, seeds
# and runs them all (FUZZ_TIME, FUZZ_TARGETS; tests/README.md), by hand:
#   CC=clang CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DBN_FUZZ=ON -DBN_SANITIZE=OFF
#   ninja -C build/fuzz fuzz_exr make_exr_seeds
#   build/fuzz/tests/fuzz/make_exr_seeds corpus-exr
#   build/fuzz/tests/fuzz/fuzz_exr -dict=tests/fuzz/exr.dict -max_total_time=600 corpus-exr
# Crashing inputs go to tests/fuzz/regressions/<target>/, which the unit tests
# read back (test_validator reads regressions/validate/, unit_exr exr/,
# unit_fuzz_regressions load/ and options/).
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BN_FUZZ=ON needs clang: configure with CC=clang")
endif()

# The code under test is compiled into each target with coverage
# instrumentation, ASan and UBSan (bn_core itself is not instrumented).
set(BN_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

add_executable(fuzz_exr fuzz_exr.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_exr.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_exr_chain.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_exr_imf.cpp
  ${PROJECT_SOURCE_DIR}/core/src/bn_atomic.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_fs.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_uri.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_budget.c
  ${PROJECT_SOURCE_DIR}/core/src/bn_error.c)
target_include_directories(fuzz_exr PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
target_compile_options(fuzz_exr PRIVATE ${BN_FUZZ_FLAGS})
target_link_options(fuzz_exr PRIVATE ${BN_FUZZ_FLAGS})
target_link_libraries(fuzz_exr PRIVATE bn_openexr m)

# Seed corpus for fuzz_exr: a few small valid chains and RGB images (DWAA,
# DWAB, B44 FLOAT: the C++ path; PIZ: the C core).
add_executable(make_exr_seeds make_exr_seeds.c ${PROJECT_SOURCE_DIR}/tests/lib/exr_fixture.cpp)
target_include_directories(make_exr_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib)
target_link_libraries(make_exr_seeds PRIVATE bn_core bn_openexr)

# JSON -> BURNISH_metals model -> validator (bn_validate_memory), with every
# core source instrumented. Seeds: tests/validator/ and the spec's examples.
get_target_property(BN_FUZZ_CORE_SOURCES bn_core SOURCES)
list(TRANSFORM BN_FUZZ_CORE_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/core/")
add_executable(fuzz_validate fuzz_validate.c ${PROJECT_SOURCE_DIR}/validator/src/bn_validate.c
  ${PROJECT_SOURCE_DIR}/validator/src/validate_core.c ${PROJECT_SOURCE_DIR}/validator/src/validate_ext.c
  ${PROJECT_SOURCE_DIR}/validator/src/validate_values.c ${PROJECT_SOURCE_DIR}/validator/src/validate_khr.c
  ${PROJECT_SOURCE_DIR}/validator/src/validate_stripped.c ${PROJECT_SOURCE_DIR}/validator/src/validate_load.c
  ${PROJECT_SOURCE_DIR}/validator/src/validate_support.c ${PROJECT_SOURCE_DIR}/validator/src/validate_arrays.c
  ${BN_FUZZ_CORE_SOURCES})
target_include_directories(fuzz_validate PRIVATE ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/validator/include)
target_compile_definitions(fuzz_validate PRIVATE BN_VERSION_STRING="${PROJECT_VERSION}")
target_compile_options(fuzz_validate PRIVATE ${BN_FUZZ_FLAGS})
target_link_options(fuzz_validate PRIVATE ${BN_FUZZ_FLAGS})

# The glTF shim (core/gltf, tinygltf's implementation included), instrumented
# in the targets that load glTF (the validator's decode rule loads the asset
# with bn_gltf_load_memory too). Draco, meshoptimizer and stb are the
# system's libraries (not instrumented).
find_package(draco CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
get_target_property(BN_FUZZ_GLTF_SOURCES bn_gltf SOURCES)
list(TRANSFORM BN_FUZZ_GLTF_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/core/gltf/")
function(bn_fuzz_with_gltf target)
  target_sources(${target} PRIVATE ${BN_FUZZ_GLTF_SOURCES})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/core/gltf)
  target_include_directories(${target} SYSTEM PRIVATE ${BN_TINYGLTF_INCLUDE_DIR} ${BN_STB_INCLUDE_DIR}
    ${BN_NLOHMANN_INCLUDE_DIR})
  target_link_libraries(${target} PRIVATE ${BN_STB_LIBRARY} draco::draco meshoptimizer::meshoptimizer bn_openexr m)
endfunction()
bn_fuzz_with_gltf(fuzz_validate)

# The whole load path (bn_gltf_load_memory -> views -> bn_ext_read -> the
# consumers' reads), every core and shim source instrumented; a GLB-aware
# custom mutator. Seeds: tests/fuzz/make_seeds.py (make fuzz).
add_executable(fuzz_load fuzz_load.c ${BN_FUZZ_CORE_SOURCES})
target_include_directories(fuzz_load PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
target_compile_definitions(fuzz_load PRIVATE BN_FUZZ_ENTRY BN_VERSION_STRING="${PROJECT_VERSION}")
target_compile_options(fuzz_load PRIVATE ${BN_FUZZ_FLAGS})
target_link_options(fuzz_load PRIVATE ${BN_FUZZ_FLAGS})
bn_fuzz_with_gltf(fuzz_load)

# The CLI's option parsers: every command's parse step (bn_cli_parse_only),
# the cli sources and the bench harness's option parsers instrumented, the
# libraries behind them linked as they are (never called in parse-only mode).
get_target_property(BN_FUZZ_CLI_SOURCES bn_cli SOURCES)
list(TRANSFORM BN_FUZZ_CLI_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/cli/")
add_executable(fuzz_options fuzz_options.c ${BN_FUZZ_CLI_SOURCES} ${PROJECT_SOURCE_DIR}/bench/harness.c)
target_include_directories(fuzz_options PRIVATE ${PROJECT_SOURCE_DIR}/cli ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(fuzz_options PRIVATE BN_FUZZ_ENTRY BN_SOURCE_DATA_DIR="${BN_SOURCE_DATA_DIR}")
target_compile_options(fuzz_options PRIVATE ${BN_FUZZ_FLAGS})
target_link_options(fuzz_options PRIVATE ${BN_FUZZ_FLAGS})
target_link_libraries(fuzz_options PRIVATE bn_core bn_validate bn_baker bn_reference bn_runtime bn_bench)

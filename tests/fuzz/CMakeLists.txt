# libFuzzer targets, built only with BN_FUZZ=ON (configure with CC=clang):
#   CC=clang cmake -S . -B build/fuzz -G Ninja -DBN_FUZZ=ON -DBN_SANITIZE=OFF
#   ninja -C build/fuzz fuzz_exr make_exr_seeds
#   build/fuzz/tests/fuzz/make_exr_seeds corpus-exr
#   build/fuzz/tests/fuzz/fuzz_exr -dict=tests/fuzz/exr.dict -max_total_time=600 corpus-exr
# Crashing inputs go to tests/fuzz/regressions/<target>/, which the unit tests
# read back (unit_exr reads regressions/exr/).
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
# bn_gltf (not instrumented): the decode rule loads the asset with bn_gltf_load_memory
target_link_libraries(fuzz_validate PRIVATE bn_gltf bn_openexr m)

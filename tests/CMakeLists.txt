# Tests, by tier (one folder each, tests/README.md is the map):
#   unit/      a library's functions on their own, on the CPU
#   parity/    the C twins against the GLSL twins, and GL's own cube addressing
#   render/    the runtime's GL foundation, assets and frames
#   stress/    many seeded random or adversarial cases
#   hostile/   the hostile suite: attacks by class through validate, bake and render (verdicts must agree)
#   cli/       the burnish command line end to end (shell scripts), and the Khronos glTF-Validator
#   golden/    frames compared with committed images; the fixtures that bake the sample levels
#   corpus/    the third-party models of ../shared/data/corpus baked, validated, rendered against the reference
#   lib/       what tests of several tiers share: bn_test.h, gpu_test.h, the scenes, lsan.supp, xvfb_run.sh
# The folders clients/, schema/, validator/ (the validator's input files), fuzz/, bench/, tools/ keep theirs.
#
# ctest labels (ctest -L LABEL); a test carries its tier's label where one exists, then what it touches:
#   unit       a library's functions on their own (CPU, a few seconds)
#   data       reads the repository's data/ (metal and CIE tables)
#   exr        the OpenEXR reader and writer
#   gltf       the glTF load/save shim (core/gltf)
#   baker      the baker (bn_baker, burnish bake)
#   reference  the reference renderer (bn_reference, burnish reference)
#   validator  the validator (bn_validate, burnish validate)
#   stress     many seeded random or adversarial cases
#   stability  scene-level numerical stability (scaled levels, adversarial placements)
#   hostile    the hostile suite (tests/hostile)
#   safety     what a hostile input or a fault must not break (hostile suite, budgets, atomic output)
#   gpu        needs an OpenGL context (OSMesa), or bakes the inputs of a test that does
#   glfw       a GLFW window (under xvfb-run)
#   parity     a C twin against its GLSL twin
#   render     the runtime's frames
#   golden     golden images, their committed inputs, and the fixtures that bake the sample levels
#   cli        the burnish command line end to end
#   corpus     third-party models (../shared/data/corpus) baked, validated and rendered (corpus/)
#   clients    third-party readers of the output (three.js, Blender, the Khronos glTF-Validator)
#   spec       the extension's JSON schemas
# A test that exits with 77 is skipped (e.g. ../shared/data or node_modules is not present).
set(BN_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/data")
# The project's shared test data (scenes, environments), next to the checkout.
get_filename_component(BN_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
# Every tier's tests find tests/ (golden/, validator/, fuzz/regressions/) through BN_TEST_SOURCE_DIR, and
# are built into, and write under, one folder: build/tests/ and build/tests/tmp/.
set(BN_TESTS_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
set(BN_TESTS_BINARY_DIR "${CMAKE_CURRENT_BINARY_DIR}")
set(BN_TEST_TMP_DIR "${CMAKE_CURRENT_BINARY_DIR}/tmp")

# bn_test_properties(name "l1;l2"): what every test shares, called after each add_test (bn_add_test calls it):
# its labels, and the LSan suppression of OSMesa's own leak (lib/lsan.supp says why; a test that never loads
# libOSMesa is unaffected).
function(bn_test_properties name labels)
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
  set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT "LSAN_OPTIONS=suppressions=${BN_TESTS_SOURCE_DIR}/lib/lsan.supp")
endfunction()

# bn_add_test(name LABELS l1;l2 [SOURCES extra.c] [LIBS lib ...]): <tier>/<name>.c, the helpers of lib/.
function(bn_add_test name)
  cmake_parse_arguments(T "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.c ${T_SOURCES})
  target_link_libraries(${name} PRIVATE bn_core ${T_LIBS})
  target_include_directories(${name} PRIVATE ${BN_TESTS_SOURCE_DIR}/lib)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${BN_TESTS_BINARY_DIR})
  target_compile_definitions(${name} PRIVATE BN_TEST_DATA_DIR="${BN_TEST_DATA_DIR}"
    BN_SHARED_DATA_DIR="${BN_SHARED_DATA_DIR}" BN_TEST_TMP_DIR="${BN_TEST_TMP_DIR}"
    BN_TEST_SOURCE_DIR="${BN_TESTS_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  bn_test_properties(${name} "${T_LABELS}")
  # exit code 77: skipped (e.g. ../shared/data is not present)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endfunction()

# The sample level baked small, for the golden, twin, render and CLI tests (fixtures in golden/).
set(BN_GOLDEN_SAMPLE_DIR ${BN_TEST_TMP_DIR}/golden_sample)
set(BN_GLOSSY_SAMPLE_DIR ${BN_TEST_TMP_DIR}/glossy_sample)

add_subdirectory(unit)
add_subdirectory(parity)
add_subdirectory(render)
add_subdirectory(stress)
add_subdirectory(hostile)
add_subdirectory(cli)
add_subdirectory(golden)
add_subdirectory(corpus)

# Third-party readers of the output, and the extension's JSON schemas (their folders hold their scripts).
add_test(NAME clients COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/clients/check_clients.sh $<TARGET_FILE:burnish>)
bn_test_properties(clients "clients")
set_tests_properties(clients PROPERTIES TIMEOUT 900)
# The glTF-Transform CLI with the extension of clients/gltf-transform: copy, optimize (Draco, meshopt).
add_test(NAME gltf_transform_roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/clients/gltf_transform_roundtrip.sh
  $<TARGET_FILE:burnish>)
bn_test_properties(gltf_transform_roundtrip "clients;gpu")
set_tests_properties(gltf_transform_roundtrip PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
add_test(NAME gltf_transform_unit COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/clients/gltf_transform_unit.mjs)
bn_test_properties(gltf_transform_unit "clients")
set_tests_properties(gltf_transform_unit PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
add_test(NAME schema_check COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schemas.mjs)
bn_test_properties(schema_check "spec")

add_subdirectory(bench)
if(BN_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(tools)

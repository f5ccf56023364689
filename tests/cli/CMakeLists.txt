# The CLI end to end: help, version, errors and exit codes, outputs.
add_test(NAME cli_fresnel COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_fresnel.sh $<TARGET_FILE:burnish>)
bn_test_properties(cli_fresnel "cli")
set_tests_properties(cli_fresnel PROPERTIES TIMEOUT 600)
add_test(NAME cli_validate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_validate.sh $<TARGET_FILE:burnish>)
bn_test_properties(cli_validate "cli;validator")
set_tests_properties(cli_validate PROPERTIES TIMEOUT 300)
add_test(NAME cli_bake COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bake.sh $<TARGET_FILE:burnish>)
bn_test_properties(cli_bake "cli;baker")
set_tests_properties(cli_bake PROPERTIES TIMEOUT 900)
# The baker's metal decisions on corpus models (skipped, 77, without ../shared/data/corpus).
add_test(NAME cli_bake_corpus COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bake_corpus.sh $<TARGET_FILE:burnish>)
bn_test_properties(cli_bake_corpus "cli;baker")
set_tests_properties(cli_bake_corpus PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

add_test(NAME cli_bake_output COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bake_output.sh $<TARGET_FILE:burnish>)
bn_test_properties(cli_bake_output "cli;baker;gltf;gpu")
set_tests_properties(cli_bake_output PROPERTIES TIMEOUT 900)
add_test(NAME cli_render COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_render.sh $<TARGET_FILE:burnish>
  ${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf ${BN_GLOSSY_SAMPLE_DIR}/rough.gltf)
bn_test_properties(cli_render "cli;render;gpu")
set_tests_properties(cli_render PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED "golden_sample;glossy_sample")
add_test(NAME cli_reference COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_reference.sh $<TARGET_FILE:burnish>
  ${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf)
bn_test_properties(cli_reference "cli;reference")
set_tests_properties(cli_reference PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED golden_sample)
# The glTF shim's output of the shared scenes through the Khronos glTF-Validator (gltf_write_samples writes them).
add_executable(gltf_write_samples gltf_write_samples.c)
target_link_libraries(gltf_write_samples PRIVATE bn_gltf)
set_target_properties(gltf_write_samples PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${BN_TESTS_BINARY_DIR})
target_compile_definitions(gltf_write_samples PRIVATE BN_SHARED_DATA_DIR="${BN_SHARED_DATA_DIR}")
add_test(NAME gltf_validate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validate.sh
  $<TARGET_FILE:gltf_write_samples> ${BN_TEST_TMP_DIR}/gltf_validate)
bn_test_properties(gltf_validate "gltf;clients")
set_tests_properties(gltf_validate PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# Skies in the compressions the OpenEXR C core cannot decode (DWAB), written at test time.
add_executable(exr_recompress exr_recompress.c ${BN_TESTS_SOURCE_DIR}/lib/exr_fixture.cpp)
target_include_directories(exr_recompress PRIVATE ${BN_TESTS_SOURCE_DIR}/lib)
target_link_libraries(exr_recompress PRIVATE bn_openexr)
set_target_properties(exr_recompress PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${BN_TESTS_BINARY_DIR})
add_test(NAME cli_exr_sky COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_exr_sky.sh $<TARGET_FILE:burnish>
  $<TARGET_FILE:exr_recompress>)
bn_test_properties(cli_exr_sky "cli;exr;baker;reference")
set_tests_properties(cli_exr_sky PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
# The last good bake is never lost: ENOSPC, SIGKILL and SIGINT at every write step, SIGINT/SIGTERM at every
# stage, through the BN_FAULT hook of bn_atomic (docs/conventions.md "Fault injection").
find_program(BN_PYTHON3 python3)
if(BN_PYTHON3)
  add_test(NAME cli_atomic_faults COMMAND ${BN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli_atomic_faults.py $<TARGET_FILE:burnish>)
  bn_test_properties(cli_atomic_faults "cli;safety")
  set_tests_properties(cli_atomic_faults PROPERTIES TIMEOUT 900)
endif()

# Tests: ctest labels unit (fast, no data), data (read data/), stress.
set(BN_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/data")
# The project's shared test data (scenes, environments), next to the checkout.
get_filename_component(BN_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# bn_add_test(name LABELS l1;l2 [SOURCES extra.c] [LIBS lib ...]): tests/<name>.c
function(bn_add_test name)
  cmake_parse_arguments(T "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.c ${T_SOURCES})
  target_link_libraries(${name} PRIVATE bn_core ${T_LIBS})
  target_compile_definitions(${name} PRIVATE BN_TEST_DATA_DIR="${BN_TEST_DATA_DIR}"
    BN_SHARED_DATA_DIR="${BN_SHARED_DATA_DIR}" BN_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp"
    BN_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # exit code 77: skipped (e.g. ../shared/data is not present)
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600 SKIP_RETURN_CODE 77)
endfunction()

bn_add_test(unit_cubemap LABELS unit)
bn_add_test(unit_probe_check LABELS unit)
bn_add_test(unit_spectrum LABELS "unit;data")
bn_add_test(unit_metals LABELS "unit;data")
bn_add_test(unit_fresnel LABELS unit)
bn_add_test(unit_fresnel_fit LABELS "unit;data")
bn_add_test(stress_fresnel LABELS stress)
bn_add_test(unit_json LABELS unit)
bn_add_test(test_validator LABELS "validator" LIBS bn_validate)
bn_add_test(unit_exr LABELS "unit;exr" LIBS bn_openexr)
bn_add_test(unit_brdf LABELS unit)
bn_add_test(unit_bake_probe LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_probe PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)

# The CLI end to end: help, version, errors and exit codes, outputs.
add_test(NAME cli_fresnel COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_fresnel.sh $<TARGET_FILE:burnish>)
set_tests_properties(cli_fresnel PROPERTIES LABELS "cli" TIMEOUT 600)
add_subdirectory(bench)
if(BN_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(tools)
add_test(NAME cli_validate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_validate.sh $<TARGET_FILE:burnish>)
set_tests_properties(cli_validate PROPERTIES LABELS "cli;validator" TIMEOUT 300)
add_test(NAME schema_check COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schemas.mjs)
set_tests_properties(schema_check PROPERTIES LABELS "spec")
# glTF load/save shim (core/gltf).
bn_add_test(unit_gltf LABELS "unit;gltf" LIBS bn_gltf)
bn_add_test(truncation_glb LABELS "gltf;stress" LIBS bn_gltf)
add_executable(gltf_write_samples gltf_write_samples.c)
target_link_libraries(gltf_write_samples PRIVATE bn_gltf)
target_compile_definitions(gltf_write_samples PRIVATE BN_SHARED_DATA_DIR="${BN_SHARED_DATA_DIR}")
add_test(NAME gltf_validate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validate.sh
  $<TARGET_FILE:gltf_write_samples> ${CMAKE_CURRENT_BINARY_DIR}/tmp/gltf_validate)
set_tests_properties(gltf_validate PROPERTIES LABELS "gltf;clients" TIMEOUT 600 SKIP_RETURN_CODE 77)
bn_add_test(unit_bake_radiance LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_radiance PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_stages LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_stages PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
# Runtime GL foundation and CPU/GPU parity (OSMesa; the GLFW case under xvfb-run).
bn_add_test(test_runtime_gpu LABELS gpu LIBS bn_runtime_internal)
bn_add_test(test_parity_gpu LABELS "gpu;parity" LIBS bn_runtime_internal)
bn_add_test(test_cube_convention LABELS gpu LIBS bn_runtime_internal)
add_test(NAME test_parity_glfw COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/xvfb_run.sh $<TARGET_FILE:test_parity_gpu> --glfw)
set_tests_properties(test_parity_glfw PROPERTIES LABELS "gpu;glfw" TIMEOUT 600 SKIP_RETURN_CODE 77)
set_tests_properties(test_runtime_gpu test_parity_gpu test_cube_convention test_parity_glfw PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
bn_add_test(unit_reflect LABELS unit)
bn_add_test(test_parity_reflect_gpu LABELS "gpu;parity" LIBS bn_runtime_internal)
set_tests_properties(test_parity_reflect_gpu PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
bn_add_test(unit_vpl LABELS unit)
bn_add_test(test_parity_vpl_gpu LABELS "gpu;parity" LIBS bn_runtime_internal)
set_tests_properties(test_parity_vpl_gpu PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
add_test(NAME cli_bake COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bake.sh $<TARGET_FILE:burnish>)
set_tests_properties(cli_bake PROPERTIES LABELS "cli;baker" TIMEOUT 900)
add_test(NAME clients COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/clients/check_clients.sh $<TARGET_FILE:burnish>)
set_tests_properties(clients PROPERTIES LABELS "clients" TIMEOUT 900)
# Runtime part 1: shading twins' parity, assets and frames, golden images, the CPU twin render.
bn_add_test(test_parity_shading LABELS "gpu;parity" LIBS bn_runtime_internal)
set_tests_properties(test_parity_shading PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
bn_add_test(test_render_gpu LABELS "gpu;render" LIBS bn_runtime_internal)
set_tests_properties(test_render_gpu PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
# The sample level baked with small settings (1.1 s under ASan), for the golden and twin tests.
set(BN_GOLDEN_SAMPLE_DIR ${CMAKE_CURRENT_BINARY_DIR}/tmp/golden_sample)
file(MAKE_DIRECTORY ${BN_GOLDEN_SAMPLE_DIR})
add_test(NAME bake_golden_sample COMMAND burnish bake ${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -o ${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf --metal silver=Ag --probe-size 64 --probe-spp 1 --vpl-paths 2000
  --vpl-bake 256 --threads 2 -q)
set_tests_properties(bake_golden_sample PROPERTIES FIXTURES_SETUP golden_sample LABELS "gpu;golden" TIMEOUT 300)
bn_add_test(test_golden LABELS "gpu;golden" LIBS bn_runtime_internal ${BN_RT_STB_LIBRARY})
target_include_directories(test_golden SYSTEM PRIVATE ${BN_RT_STB_INCLUDE_DIR})
# The golden images render committed bakes (tests/golden/input, written by tests/golden/rebake.sh with the
# fixtures' settings): the bake is not bit-identical across CPUs (rebake.sh says why), the runtime on llvmpipe is.
target_compile_definitions(test_golden PRIVATE BN_GOLDEN_SAMPLE="${CMAKE_CURRENT_SOURCE_DIR}/golden/input/cornell/cornell.gltf"
  BN_GLOSSY_SAMPLE="${CMAKE_CURRENT_SOURCE_DIR}/golden/input/rough/rough.gltf")
set_tests_properties(test_golden PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
# The committed inputs still load as valid assets of this spec (a spec change needs a rebake).
add_test(NAME golden_inputs_validate COMMAND burnish validate ${CMAKE_CURRENT_SOURCE_DIR}/golden/input/cornell/cornell.gltf
  ${CMAKE_CURRENT_SOURCE_DIR}/golden/input/rough/rough.gltf)
set_tests_properties(golden_inputs_validate PROPERTIES LABELS "golden;validator")
bn_add_test(test_twin_render LABELS "gpu;render" LIBS bn_runtime_internal)
target_compile_definitions(test_twin_render PRIVATE BN_GOLDEN_SAMPLE="${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf")
set_tests_properties(test_twin_render PROPERTIES FIXTURES_REQUIRED golden_sample
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
add_test(NAME cli_render COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_render.sh $<TARGET_FILE:burnish> ${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf
  ${CMAKE_CURRENT_BINARY_DIR}/tmp/glossy_sample/rough.gltf)
set_tests_properties(cli_render PROPERTIES LABELS "cli;render;gpu" TIMEOUT 600 FIXTURES_REQUIRED "golden_sample;glossy_sample"
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
bn_add_test(unit_glossy LABELS unit)
bn_add_test(test_parity_glossy_gpu LABELS "gpu;parity" LIBS bn_runtime_internal)
set_tests_properties(test_parity_glossy_gpu PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
# The reference renderer (burnish reference): white furnace, convergence, determinism, full mode.
bn_add_test(test_reference LABELS "unit;baker;reference" LIBS bn_baker bn_reference)
# Runtime part 2 (Thesis III, IV): variants of the sample level (tests/cornell_variant.cmake) baked small: the
# sphere rough (clusters, a GGX chain and VPLs baked), moved into the back wall, and with its probe on its surface.
set(BN_GLOSSY_SAMPLE_DIR ${CMAKE_CURRENT_BINARY_DIR}/tmp/glossy_sample)
set(BN_GLOSSY_BAKE "--metal;silver=Ag;--probe-size;32;--probe-spp;1;--vpl-paths;2000;--vpl-bake;256;--vpl-out;128;--threads;2;-q")
add_test(NAME bake_glossy_sample COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -DOUT=${BN_GLOSSY_SAMPLE_DIR}/src_rough/rough.gltf -DROUGHNESS=0.5 -DBURNISH=$<TARGET_FILE:burnish>
  -DBAKED=${BN_GLOSSY_SAMPLE_DIR}/rough.gltf "-DBAKE_ARGS=${BN_GLOSSY_BAKE}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cornell_variant.cmake)
add_test(NAME bake_wall_sample COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -DOUT=${BN_GLOSSY_SAMPLE_DIR}/src_wall/wall.gltf -DROUGHNESS=0.5 -DTRANSLATION=0,0,1.9 -DBURNISH=$<TARGET_FILE:burnish>
  -DBAKED=${BN_GLOSSY_SAMPLE_DIR}/wall.gltf "-DBAKE_ARGS=${BN_GLOSSY_BAKE}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cornell_variant.cmake)
add_test(NAME bake_ato_sample COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -DOUT=${BN_GLOSSY_SAMPLE_DIR}/src_ato/ato.gltf -DROUGHNESS=0.5 -DBURNISH=$<TARGET_FILE:burnish>
  -DBAKED=${BN_GLOSSY_SAMPLE_DIR}/ato.gltf "-DBAKE_ARGS=${BN_GLOSSY_BAKE};--probe-at;sphere=1.5,2.4,3.0"
  -P ${CMAKE_CURRENT_SOURCE_DIR}/cornell_variant.cmake)
set_tests_properties(bake_glossy_sample bake_wall_sample bake_ato_sample PROPERTIES FIXTURES_SETUP glossy_sample
  LABELS "gpu;golden" TIMEOUT 300)
bn_add_test(test_glossy_render_gpu LABELS "gpu;render" LIBS bn_runtime_internal)
target_compile_definitions(test_glossy_render_gpu PRIVATE BN_GLOSSY_SAMPLE_DIR="${BN_GLOSSY_SAMPLE_DIR}"
  BN_GOLDEN_SAMPLE="${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf")
set_tests_properties(test_glossy_render_gpu PROPERTIES FIXTURES_REQUIRED "golden_sample;glossy_sample"
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
# Scene-level numerical stability (issue 7 section 3): scaled levels, adversarial placements (GL: OSMesa).
bn_add_test(test_stability_scene LABELS "gpu;stability;baker" LIBS bn_baker bn_reference bn_runtime_internal)
target_include_directories(test_stability_scene PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
set_tests_properties(test_stability_scene PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
add_test(NAME cli_reference COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_reference.sh $<TARGET_FILE:burnish>
  ${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf)
set_tests_properties(cli_reference PROPERTIES LABELS "cli;reference" TIMEOUT 300 FIXTURES_REQUIRED golden_sample
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")

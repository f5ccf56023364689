# The fixtures: the sample level baked with small settings (1.1 s under ASan; --no-static-gi: the level
# without a VPL set, whose only metal is mirror-like), for the golden, twin, render
# and CLI tests; and its variants (lib/cornell_variant.cmake) baked small: the sphere rough (clusters, a GGX
# chain and VPLs baked), moved into the back wall, and with its probe on its surface.
file(MAKE_DIRECTORY ${BN_GOLDEN_SAMPLE_DIR})
add_test(NAME bake_golden_sample COMMAND burnish bake
  ${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -o ${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf --metal silver=Ag --no-static-gi --probe-size 64 --probe-spp 1 --vpl-paths 2000
  --vpl-bake 256 --threads 2 -q)
bn_test_properties(bake_golden_sample "gpu;golden")
set_tests_properties(bake_golden_sample PROPERTIES FIXTURES_SETUP golden_sample TIMEOUT 300)
set(BN_GLOSSY_BAKE "--metal;silver=Ag;--probe-size;32;--probe-spp;1;--vpl-paths;2000;--vpl-bake;256;--vpl-out;128;--threads;2;-q")
set(BN_VARIANT ${BN_TESTS_SOURCE_DIR}/lib/cornell_variant.cmake)
add_test(NAME bake_glossy_sample COMMAND ${CMAKE_COMMAND}
  -DIN=${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -DOUT=${BN_GLOSSY_SAMPLE_DIR}/src_rough/rough.gltf -DROUGHNESS=0.5 -DBURNISH=$<TARGET_FILE:burnish>
  -DBAKED=${BN_GLOSSY_SAMPLE_DIR}/rough.gltf "-DBAKE_ARGS=${BN_GLOSSY_BAKE}" -P ${BN_VARIANT})
add_test(NAME bake_wall_sample COMMAND ${CMAKE_COMMAND}
  -DIN=${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -DOUT=${BN_GLOSSY_SAMPLE_DIR}/src_wall/wall.gltf -DROUGHNESS=0.5 -DTRANSLATION=0,0,1.9 -DBURNISH=$<TARGET_FILE:burnish>
  -DBAKED=${BN_GLOSSY_SAMPLE_DIR}/wall.gltf "-DBAKE_ARGS=${BN_GLOSSY_BAKE}" -P ${BN_VARIANT})
add_test(NAME bake_ato_sample COMMAND ${CMAKE_COMMAND}
  -DIN=${PROJECT_SOURCE_DIR}/samples/cornell/cornell_sphere.gltf
  -DOUT=${BN_GLOSSY_SAMPLE_DIR}/src_ato/ato.gltf -DROUGHNESS=0.5 -DBURNISH=$<TARGET_FILE:burnish>
  -DBAKED=${BN_GLOSSY_SAMPLE_DIR}/ato.gltf "-DBAKE_ARGS=${BN_GLOSSY_BAKE};--probe-at;sphere=1.5,2.4,3.0" -P ${BN_VARIANT})
foreach(t bake_glossy_sample bake_wall_sample bake_ato_sample)
  bn_test_properties(${t} "gpu;golden")
endforeach()
set_tests_properties(bake_glossy_sample bake_wall_sample bake_ato_sample PROPERTIES FIXTURES_SETUP glossy_sample
  TIMEOUT 300)

# The golden images render committed bakes (golden/input, written by golden/rebake.sh with the fixtures'
# settings): the bake is not bit-identical across CPUs (rebake.sh says why), the runtime on llvmpipe is.
bn_add_test(test_golden LABELS "gpu;golden" LIBS bn_runtime_internal ${BN_RT_STB_LIBRARY})
target_include_directories(test_golden SYSTEM PRIVATE ${BN_RT_STB_INCLUDE_DIR})
target_compile_definitions(test_golden PRIVATE BN_GOLDEN_SAMPLE="${CMAKE_CURRENT_SOURCE_DIR}/input/cornell/cornell.gltf"
  BN_GLOSSY_SAMPLE="${CMAKE_CURRENT_SOURCE_DIR}/input/rough/rough.gltf")
# The committed inputs still load as valid assets of this spec (a spec change needs a rebake).
add_test(NAME golden_inputs_validate COMMAND burnish validate
  ${CMAKE_CURRENT_SOURCE_DIR}/input/cornell/cornell.gltf ${CMAKE_CURRENT_SOURCE_DIR}/input/rough/rough.gltf)
bn_test_properties(golden_inputs_validate "golden;validator")

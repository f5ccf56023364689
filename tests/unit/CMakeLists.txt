# Unit tests: a library's functions on their own, on the CPU.
bn_add_test(unit_cubemap LABELS unit)
bn_add_test(unit_probe_check LABELS unit)
bn_add_test(unit_spectrum LABELS "unit;data")
bn_add_test(unit_metals LABELS "unit;data")
bn_add_test(unit_fresnel LABELS unit)
bn_add_test(unit_fresnel_fit LABELS "unit;data")
bn_add_test(unit_json LABELS unit)
bn_add_test(unit_exr LABELS "unit;exr" LIBS bn_openexr)
# Every OpenEXR compression, fixtures written at test time with the C++ API.
bn_add_test(unit_exr_codecs LABELS "unit;exr" SOURCES ${BN_TESTS_SOURCE_DIR}/lib/exr_fixture.cpp LIBS bn_openexr)
bn_add_test(unit_brdf LABELS unit)
bn_add_test(unit_reflect LABELS unit)
bn_add_test(unit_vpl LABELS unit)
bn_add_test(unit_glossy LABELS unit)
# The validator against its input files (tests/validator/) and the spec's examples.
bn_add_test(test_validator LABELS "validator" LIBS bn_validate)
# glTF load/save shim (core/gltf).
bn_add_test(unit_gltf_load LABELS "unit;gltf" LIBS bn_gltf)
bn_add_test(unit_gltf_save LABELS "unit;gltf" LIBS bn_gltf)
bn_add_test(unit_gltf_draco LABELS "unit;gltf" LIBS bn_gltf)
bn_add_test(unit_gltf_views LABELS "unit;gltf" LIBS bn_gltf)
bn_add_test(unit_gltf_quant LABELS "unit;gltf" LIBS bn_gltf)
# EXT_meshopt_compression: the test encodes its own files with libmeshoptimizer.
find_package(meshoptimizer CONFIG REQUIRED)
bn_add_test(unit_gltf_meshopt LABELS "unit;gltf" LIBS bn_gltf meshoptimizer::meshoptimizer)
# Compression kept on save (Draco, meshopt decoded here again), blobs, the corpus carried over.
bn_add_test(unit_gltf_save_compress LABELS "unit;gltf" LIBS bn_gltf meshoptimizer::meshoptimizer)
# The baker's stages (their internal headers in baker/src).
bn_add_test(unit_bake_probe LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_probe PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_radiance LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_radiance PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_radiance_vis LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_radiance_vis PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_stages LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_stages PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
# The baker's decisions on textured, instanced levels and the --dynamic selectors (a PNG written with libstb).
bn_add_test(unit_bake_texels LABELS "unit;baker" LIBS bn_baker ${BN_STB_LIBRARY})
target_include_directories(unit_bake_texels PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
target_include_directories(unit_bake_texels SYSTEM PRIVATE ${BN_STB_INCLUDE_DIR})
# The reference renderer (burnish reference): white furnace, convergence, determinism, full mode.
bn_add_test(test_reference LABELS "unit;baker;reference" LIBS bn_baker bn_reference)
# The scene layer's flattening of instances, skins, morphs, texture transforms, selectors; the reference's
# dynamic meshes; a corpus check (skipped parts without ../shared/data/corpus).
bn_add_test(unit_scene LABELS "unit;scene;reference" LIBS bn_reference)
# The fuzz targets' bodies (tests/fuzz/fuzz_load.c, fuzz_options.c) on the
# inputs they once failed on (tests/fuzz/regressions/load/, options/) and on
# hand-made inputs with known outcomes.
bn_add_test(unit_fuzz_regressions LABELS "unit;gltf;cli"
  SOURCES ${BN_TESTS_SOURCE_DIR}/fuzz/fuzz_load.c ${BN_TESTS_SOURCE_DIR}/fuzz/fuzz_options.c LIBS bn_gltf bn_cli)
target_include_directories(unit_fuzz_regressions PRIVATE ${BN_TESTS_SOURCE_DIR}/fuzz)

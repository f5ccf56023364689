# Unit tests: a library's functions on their own, on the CPU.
bn_add_test(unit_cubemap LABELS unit)
bn_add_test(unit_probe_check LABELS unit)
bn_add_test(unit_spectrum LABELS "unit;data")
bn_add_test(unit_metals LABELS "unit;data")
bn_add_test(unit_fresnel LABELS unit)
bn_add_test(unit_fresnel_fit LABELS "unit;data")
bn_add_test(unit_json LABELS unit)
bn_add_test(unit_exr LABELS "unit;exr" LIBS bn_openexr)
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
# EXT_meshopt_compression: the test encodes its own files with libmeshoptimizer.
find_package(meshoptimizer CONFIG REQUIRED)
bn_add_test(unit_gltf_meshopt LABELS "unit;gltf" LIBS bn_gltf meshoptimizer::meshoptimizer)
# The baker's stages (their internal headers in baker/src).
bn_add_test(unit_bake_probe LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_probe PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_radiance LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_radiance PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_radiance_vis LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_radiance_vis PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
bn_add_test(unit_bake_stages LABELS "unit;baker" LIBS bn_baker)
target_include_directories(unit_bake_stages PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
# The reference renderer (burnish reference): white furnace, convergence, determinism, full mode.
bn_add_test(test_reference LABELS "unit;baker;reference" LIBS bn_baker bn_reference)

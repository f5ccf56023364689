# The runtime: the GL foundation, assets and frames (OSMesa), and the rough variants' frames.
bn_add_test(test_runtime LABELS gpu LIBS bn_runtime_internal)
bn_add_test(test_render LABELS "gpu;render" LIBS bn_runtime_internal)
bn_add_test(test_glossy_render LABELS "gpu;render" LIBS bn_runtime_internal)
target_compile_definitions(test_glossy_render PRIVATE BN_GLOSSY_SAMPLE_DIR="${BN_GLOSSY_SAMPLE_DIR}"
  BN_GOLDEN_SAMPLE="${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf")
set_tests_properties(test_glossy_render PROPERTIES FIXTURES_REQUIRED "golden_sample;glossy_sample")
# Third-party assets of ../shared/data/corpus: texture transforms, instancing, skins and morph targets (77: absent).
bn_add_test(test_corpus_render LABELS "gpu;render" LIBS bn_runtime_internal)
# A dynamic dielectric lit only by a sky (its probe's diffuse irradiance) against burnish reference (77: no sky).
bn_add_test(test_dynamic_sky LABELS "gpu;render;reference" LIBS bn_runtime_internal)
target_compile_definitions(test_dynamic_sky PRIVATE BN_BURNISH="$<TARGET_FILE:burnish>")
add_dependencies(test_dynamic_sky burnish)

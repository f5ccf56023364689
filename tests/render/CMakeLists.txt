# The runtime: the GL foundation, assets and frames (OSMesa), and the rough variants' frames.
bn_add_test(test_runtime LABELS gpu LIBS bn_runtime_internal)
bn_add_test(test_render LABELS "gpu;render" LIBS bn_runtime_internal)
bn_add_test(test_glossy_render LABELS "gpu;render" LIBS bn_runtime_internal)
target_compile_definitions(test_glossy_render PRIVATE BN_GLOSSY_SAMPLE_DIR="${BN_GLOSSY_SAMPLE_DIR}"
  BN_GOLDEN_SAMPLE="${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf")
set_tests_properties(test_glossy_render PROPERTIES FIXTURES_REQUIRED "golden_sample;glossy_sample")

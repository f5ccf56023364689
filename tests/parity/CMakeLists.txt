# The C twins against the GLSL twins on llvmpipe (OSMesa; the GLFW case under xvfb-run), GL's own cube
# addressing, and the CPU twin render of the sample level.
bn_add_test(test_parity LABELS "gpu;parity" LIBS bn_runtime_internal)
add_test(NAME test_parity_glfw COMMAND ${BN_TESTS_SOURCE_DIR}/lib/xvfb_run.sh $<TARGET_FILE:test_parity> --glfw)
bn_test_properties(test_parity_glfw "gpu;glfw")
set_tests_properties(test_parity_glfw PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
bn_add_test(test_parity_shading LABELS "gpu;parity" LIBS bn_runtime_internal)
bn_add_test(test_parity_reflect LABELS "gpu;parity" LIBS bn_runtime_internal)
bn_add_test(test_parity_vpl LABELS "gpu;parity" LIBS bn_runtime_internal)
bn_add_test(test_parity_glossy LABELS "gpu;parity" LIBS bn_runtime_internal)
bn_add_test(test_cube_convention LABELS gpu LIBS bn_runtime_internal)
bn_add_test(test_twin_render LABELS "gpu;render" LIBS bn_runtime_internal)
target_compile_definitions(test_twin_render PRIVATE BN_GOLDEN_SAMPLE="${BN_GOLDEN_SAMPLE_DIR}/cornell.gltf")
set_tests_properties(test_twin_render PROPERTIES FIXTURES_REQUIRED golden_sample)

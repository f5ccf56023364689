# Many seeded random or adversarial cases.
bn_add_test(stress_fresnel LABELS stress)
bn_add_test(truncation_glb LABELS "gltf;stress" LIBS bn_gltf)
# Scene-level numerical stability: scaled levels, adversarial placements (GL: OSMesa).
bn_add_test(test_stability_scene LABELS "gpu;stability;baker" LIBS bn_baker bn_reference bn_runtime_internal)
target_include_directories(test_stability_scene PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)
# Work linear in the node graph (docs/conventions.md, "Linear in the node graph"): validate, bake and
# render of parent chains and flat lists of 10^3..10^6 nodes, the fitted exponent of the time below 1.3.
# Under the sanitizer build 10^6 nodes cost 25-110 s a run: bake is capped at 10^5, and so are the flat
# graph's validate and render (10^6 stays for the chain's validate and render). Measured: 108 s alone on
# 2 shared cores, 310 s beside ctest -j2 -L "unit|render|baker" (hence TIMEOUT 900).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME test_node_scaling COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_node_scaling.py
  --burnish $<TARGET_FILE:burnish> --out ${BN_TEST_TMP_DIR}/node_scaling
  --cap bake=100000 --cap validate:flat=100000 --cap render:flat=100000 --timeout 400)
bn_test_properties(test_node_scaling "stress;safety")
set_tests_properties(test_node_scaling PROPERTIES TIMEOUT 900)

# Many seeded random or adversarial cases.
bn_add_test(stress_fresnel LABELS stress)
bn_add_test(truncation_glb LABELS "gltf;stress" LIBS bn_gltf)
# Scene-level numerical stability: scaled levels, adversarial placements (GL: OSMesa).
bn_add_test(test_stability_scene LABELS "gpu;stability;baker" LIBS bn_baker bn_reference bn_runtime_internal)
target_include_directories(test_stability_scene PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)

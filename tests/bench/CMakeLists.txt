# Benchmarks (run by `make bench` through tests/bench/run.sh, never by ctest).
get_target_property(BN_CORE_SOURCES bn_core SOURCES)
list(TRANSFORM BN_CORE_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/core/")
foreach(d 1 2 3 4 5 6)
  add_executable(fresnel_dip_sweep_${d} fresnel_dip_sweep.c ${BN_CORE_SOURCES})
  target_include_directories(fresnel_dip_sweep_${d} PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
  target_link_libraries(fresnel_dip_sweep_${d} PRIVATE m bn_openexr)
  target_compile_definitions(fresnel_dip_sweep_${d} PRIVATE BN_RATIONAL_DIP_EXP=${d}
    BN_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/data" BN_VERSION_STRING="${PROJECT_VERSION}")
endforeach()
# GGX prefilter vs Filament's cmgen vs a brute-force convolution (run.sh).
add_executable(bench_prefilter bench_prefilter.c)
target_link_libraries(bench_prefilter PRIVATE bn_baker bn_openexr)
target_include_directories(bench_prefilter PRIVATE ${PROJECT_SOURCE_DIR}/baker/src)

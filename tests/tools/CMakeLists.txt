# Developer tools that (re)generate committed test fixtures; not run by ctest.
add_executable(make_probe_fixtures make_probe_fixtures.c)
target_link_libraries(make_probe_fixtures PRIVATE bn_core bn_openexr)
add_executable(make_example_probes make_example_probes.c)
target_link_libraries(make_example_probes PRIVATE bn_core)
# The tables and minimax coefficients of core/include/bn/bn_fastmath.h.
add_executable(make_fastmath_tables make_fastmath_tables.c)
target_link_libraries(make_fastmath_tables PRIVATE m)

# bn_bench: the studies of `burnish bench <study>` and their shared harness
# (options, timing, metrics, tables, plots). Prints only into the streams
# the caller hands it.
add_library(bn_bench STATIC
  harness.c
  fresnel_study.c
  fresnel.c
  bake.c
  render.c
  reflection.c
  vpl.c
  glossy.c
)
target_include_directories(bn_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bn_bench PUBLIC bn_core bn_baker bn_reference bn_runtime)

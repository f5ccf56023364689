# burnish: the command-line tool (argument parsing and printing only).
add_executable(burnish
  main.c
  cli_util.c
  fresnel_study.c
  cmd_metals.c
  cmd_bench.c
  bench_fresnel.c
  bench_bake.c
  cmd_validate.c
  cmd_bake.c
  cli_render.c
  cmd_render.c
  cmd_view.c
  bench_render.c
  cmd_reference.c
  bench_reflection.c
  bench_vpl.c
  bench_glossy.c
)
target_link_libraries(burnish PRIVATE bn_core bn_validate bn_baker bn_reference bn_runtime)
target_compile_definitions(burnish PRIVATE BN_SOURCE_DATA_DIR="${BN_SOURCE_DATA_DIR}")
install(TARGETS burnish RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

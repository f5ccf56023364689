# burnish: the command-line tool (argument parsing and printing only; the
# studies of `burnish bench` are the bn_bench library).
add_executable(burnish
  main.c
  cli_util.c
  cmd_metals.c
  cmd_bench.c
  cmd_validate.c
  cmd_bake.c
  cli_render.c
  cmd_render.c
  cmd_view.c
  cmd_reference.c
)
target_link_libraries(burnish PRIVATE bn_core bn_validate bn_baker bn_reference bn_runtime bn_bench)
target_compile_definitions(burnish PRIVATE BN_SOURCE_DATA_DIR="${BN_SOURCE_DATA_DIR}")
install(TARGETS burnish RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

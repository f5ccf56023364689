# burnish: the command-line tool (argument parsing and printing only; the
# studies of `burnish bench` are the bn_bench library). The commands are the
# bn_cli library (cli.h), main.c dispatches to them: tests/fuzz/fuzz_options.c
# and tests/unit/unit_fuzz_regressions.c call the commands' parsers too.
set(BN_CLI_SOURCES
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
add_library(bn_cli STATIC ${BN_CLI_SOURCES})
target_include_directories(bn_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bn_cli PUBLIC bn_core bn_validate bn_baker bn_reference bn_runtime bn_bench)
target_compile_definitions(bn_cli PRIVATE BN_SOURCE_DATA_DIR="${BN_SOURCE_DATA_DIR}")
add_executable(burnish main.c)
target_link_libraries(burnish PRIVATE bn_cli)
install(TARGETS burnish RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

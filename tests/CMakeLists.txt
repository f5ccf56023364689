# Tests: ctest labels unit (fast, no data), data (read data/), stress.
set(BN_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/data")

function(bn_add_test name)
  cmake_parse_arguments(T "" "" "LABELS;SOURCES" ${ARGN})
  add_executable(${name} ${name}.c ${T_SOURCES})
  target_link_libraries(${name} PRIVATE bn_core)
  target_compile_definitions(${name} PRIVATE BN_TEST_DATA_DIR="${BN_TEST_DATA_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600)
endfunction()

bn_add_test(unit_cubemap LABELS unit)
bn_add_test(unit_spectrum LABELS "unit;data")
bn_add_test(unit_metals LABELS "unit;data")
bn_add_test(unit_fresnel LABELS unit)
bn_add_test(unit_fresnel_fit LABELS "unit;data")
bn_add_test(stress_fresnel LABELS stress)

# The CLI end to end: help, version, errors and exit codes, outputs.
add_test(NAME cli_fresnel COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_fresnel.sh $<TARGET_FILE:burnish>)
set_tests_properties(cli_fresnel PROPERTIES LABELS "cli" TIMEOUT 600)
add_subdirectory(bench)

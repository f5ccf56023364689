# The corpus of third-party models (../shared/data/corpus, SOURCES.md there) run as a user would:
# corpus_test.sh says what is checked and with which tolerances; docs/CORPUS.md has the table.
# Split by the models' first letters so that ctest -j runs the parts side by side.
add_executable(corpus_compare corpus_compare.c)
target_link_libraries(corpus_compare PRIVATE bn_core)
set_target_properties(corpus_compare PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${BN_TESTS_BINARY_DIR})
foreach(part "A-C" "D" "M" "R-S" "T-Z")
  string(REPLACE "-" "" id "${part}")
  add_test(NAME corpus_${id} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus_test.sh $<TARGET_FILE:burnish>
    $<TARGET_FILE:corpus_compare> ${BN_SHARED_DATA_DIR}/corpus ${BN_SHARED_DATA_DIR}/env/KernerEnvLatLong.exr
    ${BN_TEST_TMP_DIR}/corpus_${id} "^[${part}]")
  bn_test_properties(corpus_${id} "corpus;cli;gpu")
  set_tests_properties(corpus_${id} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endforeach()

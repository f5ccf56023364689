# The hostile suite (README.md here): every case through validate, bake and
# render on this build (the sanitizer build in make test), verdicts agreeing,
# no crash, hang, sanitizer report or exit 5; prints the table per class and
# the budget figures.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME hostile_suite COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_hostile.py
  --burnish $<TARGET_FILE:burnish> --out ${BN_TEST_TMP_DIR}/hostile --jobs 2 --report ${BN_TEST_TMP_DIR}/hostile.tsv)
bn_test_properties(hostile_suite "hostile;safety;cli;gpu")
set_tests_properties(hostile_suite PROPERTIES TIMEOUT 1200)

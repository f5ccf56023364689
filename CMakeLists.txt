# burnish: realistic metals for real-time 3D (Lazányi 2008), baker + runtime + validator.
cmake_minimum_required(VERSION 3.25)
project(burnish VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BN_WERROR   "Treat warnings as errors" ON)
option(BN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BN_FUZZ     "Build the libFuzzer targets (needs clang)" OFF)
option(BN_TESTS    "Build the tests" ON)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

include(GNUInstallDirs)

# Warnings for every target of the project (not for third-party headers).
# -Wformat-truncation is off: paths and messages are built with snprintf into
# fixed buffers on purpose; a truncated path fails to open and is reported.
set(BN_WARN -Wall -Wextra -Wshadow -Wpointer-arith -Wformat=2 -Wvla "$<$<COMPILE_LANG_AND_ID:C,GNU>:-Wno-format-truncation>" "$<$<COMPILE_LANG_AND_ID:CXX,GNU>:-Wno-format-truncation>")
set(BN_WARN_C -Wstrict-prototypes -Wmissing-prototypes)
if(BN_WERROR)
  list(APPEND BN_WARN -Werror)
endif()
add_compile_options(${BN_WARN} "$<$<COMPILE_LANGUAGE:C>:${BN_WARN_C}>")
# glibc: POSIX functions (clock_gettime, mkstemp, strdup ...) under -std=c11.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

if(BN_SANITIZE)
  # -O1: sanitizer builds stay fast enough for the stress tests and the CLI tests.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the measured data lives: installed next to the binary's prefix, and the
# source tree's copy for runs from the build tree (the CLI tries both, after
# --data-dir and $BURNISH_DATA_DIR).
set(BN_INSTALL_DATA_DIR "${CMAKE_INSTALL_FULL_DATADIR}/burnish")
set(BN_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(core)
add_subdirectory(validator)
add_subdirectory(scene)
add_subdirectory(baker)
add_subdirectory(reference)
add_subdirectory(runtime)
add_subdirectory(bench)
add_subdirectory(cli)

if(BN_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # The layering of docs/architecture.md on the sources' #include lines.
  add_test(NAME layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-layers.sh ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(layers PROPERTIES LABELS "unit")
endif()

install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/burnish)

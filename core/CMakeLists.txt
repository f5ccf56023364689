# bn_core: GL-free C11 library shared by baker, runtime, validator and CLI.
add_library(bn_core STATIC
  src/bn_error.c
  src/bn_math.c
  src/bn_csv.c
  src/bn_cubemap.c
  src/bn_spectrum.c
  src/bn_metals.c
  src/bn_fresnel.c
  src/bn_fresnel_fit.c
  src/bn_timer.c
  src/bn_atomic.c
  src/bn_uri.c
  src/bn_json.c
  src/bn_diag.c
  src/bn_ext.c
)
target_include_directories(bn_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bn_core PUBLIC m)
target_compile_definitions(bn_core PUBLIC BN_VERSION_STRING="${PROJECT_VERSION}")

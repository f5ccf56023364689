# bn_validate: the BURNISH_metals validator (rules as checklists), C11.
add_library(bn_validate STATIC src/bn_validate.c src/validate_core.c src/validate_ext.c src/validate_values.c src/validate_khr.c
  src/validate_stripped.c src/validate_load.c
  src/validate_support.c src/validate_arrays.c)
target_include_directories(bn_validate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bn_validate PUBLIC bn_core PRIVATE bn_gltf)

# cornell_variant.cmake: a variant of the sample level for the runtime's
# Thesis III / IV tests (cmake -P, run as a ctest fixture):
#   cmake -DIN=samples/cornell/cornell_sphere.gltf -DOUT=dir/variant.gltf
#         [-DROUGHNESS=0.5] [-DTRANSLATION=0,0,1.9] -P cornell_variant.cmake
# ROUGHNESS replaces the silver sphere's roughnessFactor (0.05); TRANSLATION
# moves the sphere node (by default it has none). The buffer
# cornell_sphere.bin is copied next to OUT (the glTF refers to it by name).
if(NOT IN OR NOT OUT)
  message(FATAL_ERROR "cornell_variant.cmake: IN and OUT are required")
endif()
file(READ "${IN}" text)
if(ROUGHNESS)
  string(FIND "${text}" "\"roughnessFactor\": 0.05" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "cornell_variant.cmake: the silver sphere's roughnessFactor 0.05 is not in ${IN}")
  endif()
  string(REPLACE "\"roughnessFactor\": 0.05" "\"roughnessFactor\": ${ROUGHNESS}" text "${text}")
endif()
if(TRANSLATION)
  set(node "\"name\": \"sphere\",\n      \"mesh\": 16,")
  string(FIND "${text}" "${node}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "cornell_variant.cmake: the sphere node is not in ${IN}")
  endif()
  string(REPLACE "${node}" "\"name\": \"sphere\",\n      \"translation\": [${TRANSLATION}],\n      \"mesh\": 16," text "${text}")
endif()
get_filename_component(dir "${OUT}" DIRECTORY)
get_filename_component(src "${IN}" DIRECTORY)
file(MAKE_DIRECTORY "${dir}")
file(WRITE "${OUT}" "${text}")
file(COPY "${src}/cornell_sphere.bin" DESTINATION "${dir}")
# With BURNISH and BAKED: bake the variant (BAKE_ARGS: the bake's options,
# a ;-list) into BAKED.
if(BURNISH AND BAKED)
  execute_process(COMMAND "${BURNISH}" bake "${OUT}" -o "${BAKED}" ${BAKE_ARGS} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cornell_variant.cmake: burnish bake ${OUT} failed (${rc})")
  endif()
endif()

# bn_reference: the reference path tracer (`burnish reference`), a sibling of
# the baker on the scene layer (bn_scene): the same level, the same static
# radiance.
file(GLOB BN_REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(bn_reference STATIC ${BN_REFERENCE_SOURCES})
target_include_directories(bn_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bn_reference PUBLIC bn_core bn_scene)

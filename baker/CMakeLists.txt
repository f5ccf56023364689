# bn_baker: the baking pipeline (one file per stage, src/bake.h lists them),
# on the scene layer (bn_scene). Sources are globbed so that every stage file
# in src/ is built.
file(GLOB BN_BAKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(bn_baker STATIC ${BN_BAKER_SOURCES})
target_include_directories(bn_baker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bn_baker PUBLIC bn_core bn_scene)

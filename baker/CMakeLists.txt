# bn_baker: the baking pipeline (one file per stage, src/bake.h lists them).
# Sources are globbed so that every stage file in src/ is built.
file(GLOB BN_BAKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
find_path(BN_EMBREE_INCLUDE_DIR embree3/rtcore.h REQUIRED)
find_library(BN_EMBREE_LIBRARY NAMES embree3 REQUIRED)
find_package(Threads REQUIRED)
add_library(bn_baker STATIC ${BN_BAKER_SOURCES})
target_include_directories(bn_baker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(bn_baker SYSTEM PRIVATE ${BN_EMBREE_INCLUDE_DIR})
target_link_libraries(bn_baker PUBLIC bn_core PRIVATE ${BN_EMBREE_LIBRARY} Threads::Threads)
if(TARGET bn_gltf)
  target_link_libraries(bn_baker PUBLIC bn_gltf)
endif()

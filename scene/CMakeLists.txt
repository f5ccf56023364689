# bn_scene: the scene layer under the baker and the reference renderer (the
# level, Embree, surfaces, sampling, VPL light paths, the static radiance);
# scn/scn.h lists its files.
file(GLOB BN_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
find_path(BN_EMBREE_INCLUDE_DIR embree3/rtcore.h REQUIRED)
find_library(BN_EMBREE_LIBRARY NAMES embree3 REQUIRED)
find_package(Threads REQUIRED)
add_library(bn_scene STATIC ${BN_SCENE_SOURCES})
target_include_directories(bn_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(bn_scene SYSTEM PUBLIC ${BN_EMBREE_INCLUDE_DIR})
target_link_libraries(bn_scene PUBLIC bn_core bn_validate ${BN_EMBREE_LIBRARY} Threads::Threads)
if(TARGET bn_gltf)
  target_link_libraries(bn_scene PUBLIC bn_gltf)
endif()

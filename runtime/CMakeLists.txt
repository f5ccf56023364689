# bn_runtime: the real-time side: contexts (OSMesa headless, GLFW windows),
# the GL 4.5 function table, shader loading (#include, #line, #define
# permutations), readback and image output; assets (baked glTF -> GPU),
# cameras, frames (core PBR + the dynamic metals), on-screen text. No GL symbol is linked
# directly: the table is filled from the context's get-proc-address, and
# libGL is never linked (libOSMesa exports every gl* symbol itself).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BN_OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(BN_GLFW REQUIRED IMPORTED_TARGET glfw3)
# stb_image_write comes from libstb (libstb-dev), named explicitly.
find_path(BN_RT_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(BN_RT_STB_LIBRARY stb REQUIRED)

add_library(bn_runtime STATIC
  src/rt_context.c
  src/rt_gl.c
  src/rt_backend_osmesa.c
  src/rt_backend_glfw.c
  src/rt_shader.c
  src/rt_image.c
  src/rt_asset.c
  src/rt_asset_scene.c
  src/rt_asset_mesh.c
  src/rt_asset_material.c
  src/rt_asset_probe.c
  src/rt_camera.c
  src/rt_render_program.c
  src/rt_render.c
  src/rt_text.c
  src/rt_font.c
)
target_include_directories(bn_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(bn_runtime SYSTEM PRIVATE ${BN_RT_STB_INCLUDE_DIR})
target_link_libraries(bn_runtime PUBLIC bn_core bn_validate bn_gltf PRIVATE PkgConfig::BN_OSMESA PkgConfig::BN_GLFW ${BN_RT_STB_LIBRARY})
# The compiled-in shader directory: the source tree's shaders/ (overridden by
# the context desc, then by $BURNISH_SHADER_DIR).
set(BN_SOURCE_SHADER_DIR "${PROJECT_SOURCE_DIR}/shaders")
set_source_files_properties(src/rt_context.c PROPERTIES COMPILE_DEFINITIONS BN_SHADER_DIR="${BN_SOURCE_SHADER_DIR}")

# The runtime's internal headers (rt_gl.h: the GL table; rt_shader.h: the
# shader loader; rt_asset.h: the asset record and the probe upload), for the
# runtime's own parts and the GPU tests.
add_library(bn_runtime_internal INTERFACE)
target_include_directories(bn_runtime_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bn_runtime_internal INTERFACE bn_runtime)

# bn_gltf: glTF 2.0 load/save for C (bn_gltf.h), a C++17 shim over Debian's
# tinygltf 2.7.0 (header-only use, implementation compiled in
# tinygltf_impl.cpp) with Draco decoding and encoding and meshopt decoding.
#
# Never link -ltinygltf: libdraco.so exports an older tinygltf of its own, and
# only the definitions compiled here are guaranteed to be the ones called
# (docs/ecosystem.md §1). stb_image comes from libstb, named explicitly (libdraco
# happens to export stbi_* too) and listed before draco.
find_package(draco CONFIG REQUIRED)
# EXT_meshopt_compression decoding: Debian libmeshoptimizer-dev 0.18 (docs/ecosystem.md).
find_package(meshoptimizer CONFIG REQUIRED)
find_path(BN_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_path(BN_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_path(BN_NLOHMANN_INCLUDE_DIR json.hpp PATH_SUFFIXES nlohmann REQUIRED)
find_library(BN_STB_LIBRARY stb REQUIRED)

# The shim over tinygltf, one concern a file (README.md says which holds what).
add_library(bn_gltf STATIC
  tinygltf_impl.cpp
  gltf_common.cpp
  gltf_accessor.cpp
  gltf_load.cpp
  gltf_load_resources.cpp
  gltf_load_prepare.cpp
  gltf_load_meshopt.cpp
  gltf_load_check.cpp
  gltf_view.cpp
  gltf_pose.cpp
  gltf_ext.cpp
  gltf_save.cpp
  gltf_save_edit.cpp
  gltf_save_model.cpp
  gltf_save_json.cpp
  bn_draco_enc.cpp
)
set_target_properties(bn_gltf PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
# Third-party headers as SYSTEM includes: their warnings stay out of -Werror.
target_include_directories(bn_gltf SYSTEM PRIVATE
  ${BN_TINYGLTF_INCLUDE_DIR} ${BN_STB_INCLUDE_DIR} ${BN_NLOHMANN_INCLUDE_DIR})
target_link_libraries(bn_gltf PUBLIC bn_core PRIVATE ${BN_STB_LIBRARY} draco::draco meshoptimizer::meshoptimizer)

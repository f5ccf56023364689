# bn_core: GL-free C11 library shared by baker, runtime, validator and CLI.
add_library(bn_core STATIC
  src/bn_error.c
  src/bn_budget.c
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
  src/bn_fs.c
  src/bn_json.c
  src/bn_diag.c
  src/bn_ext.c
  src/bn_probe_check.c
  src/bn_exr.c
  src/bn_exr_chain.c
  src/bn_exr_imf.cpp
  src/bn_brdf.c
  src/bn_reflect.c
  src/bn_glossy.c
  src/bn_vpl.c
)
target_include_directories(bn_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bn_core PUBLIC m)
# OpenEXR 3.1: the C core (openexr.h, libOpenEXRCore) for bn_exr.c, and the
# C++ library (Imf::InputFile, libOpenEXR) for bn_exr_imf.cpp, which decodes
# the DWAA/DWAB images the C core cannot (docs/ecosystem.md §6). An
# imported target, so that targets that compile bn_core's sources themselves
# (tests/bench, tests/fuzz) can link it too.
find_path(BN_OPENEXR_INCLUDE_DIR openexr.h PATH_SUFFIXES OpenEXR REQUIRED)
find_library(BN_OPENEXR_CORE_LIBRARY NAMES OpenEXRCore-3_1 OpenEXRCore REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
add_library(bn_openexr INTERFACE IMPORTED GLOBAL)
target_include_directories(bn_openexr SYSTEM INTERFACE ${BN_OPENEXR_INCLUDE_DIR})
target_link_libraries(bn_openexr INTERFACE ${BN_OPENEXR_CORE_LIBRARY} OpenEXR::OpenEXR)
target_link_libraries(bn_core PRIVATE bn_openexr)
target_compile_definitions(bn_core PUBLIC BN_VERSION_STRING="${PROJECT_VERSION}")

# bn_gltf: the glTF load/save shim (C++17 over tinygltf + Draco).
add_subdirectory(gltf)

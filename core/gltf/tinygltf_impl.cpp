/* tinygltf_impl.cpp: the one translation unit that holds tinygltf 2.7.0's
 * implementation (Debian's header-only use), with Draco decoding.
 *
 * Nothing else belongs here. Compiling the implementation into our own
 * library (and never linking -ltinygltf) makes these definitions win over the
 * older tinygltf copy that Debian's libdraco.so exports (docs/ecosystem.md §1).
 * stb_image / stb_image_write come from libstb (-lstb, named explicitly), so
 * no STB_*_IMPLEMENTATION is defined here. The include directories are marked
 * SYSTEM in core/gltf/CMakeLists.txt, so the project's -Werror applies to our
 * code only.
 */
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_ENABLE_DRACO
#include <tiny_gltf.h>

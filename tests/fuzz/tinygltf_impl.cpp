// tinygltf's implementation, compiled with the fuzzers' instrumentation.
// Images are never decoded (core/gltf_loader.cpp installs its own loader),
// so stb_image is left out.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

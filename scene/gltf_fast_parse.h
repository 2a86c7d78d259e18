// The loader's fast path: the two arrays that grow with a scene's light
// count -- the top-level "nodes" and extensions.KHR_lights_punctual.lights --
// read straight from the JSON text into GltfRecords (scene/gltf_records.h),
// and the rest of the document handed to tinygltf with those two arrays
// replaced by [] (a few KB for a file of many lights). tinygltf builds a
// Node, a Light and generic Value trees for each of them (the nodes'
// extensions, and the whole KHR_lights_punctual object once more for
// Model::extensions); that, not parsing, was the load time.
//
// Equal to the generic path by construction: values are read with
// tinygltf's meaning (gltf_records.h), and whatever tinygltf itself would
// judge -- a node or light that is not an object, a light without a string
// "type", a spot without a "spot" object, malformed JSON in the arrays, a
// key of interest given twice -- makes readNodesAndLights return false, and
// the loader hands the whole file to tinygltf, which answers as before.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "scene/gltf_records.h"

namespace tessera::gltf {

// A byte range [begin, end) of the JSON text.
struct TextRange {
  size_t begin = 0, end = 0;
};

struct FastParse {
  GltfRecords records;
  bool has_nodes = false;       // records.nodes were read from the text (else the model has them)
  bool has_lights = false;      // records.lights likewise
  std::vector<TextRange> cuts;  // the arrays read, in text order

  size_t cutBytes() const {
    size_t n = 0;
    for (const TextRange& c : cuts) n += c.end - c.begin;
    return n;
  }
};

// Reads the nodes and lights of the JSON document [text, text + size).
// false: nothing was read, or tinygltf must read the file whole.
bool readNodesAndLights(const char* text, size_t size, FastParse& out);

// The document with every cut replaced by "[]", then `pad` spaces.
std::string reducedText(const char* text, size_t size, const std::vector<TextRange>& cuts,
                        size_t pad = 0);

}  // namespace tessera::gltf

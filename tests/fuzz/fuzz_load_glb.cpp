// libFuzzer: bytes as a .glb. Input that starts with "glTF" is used as it is
// (the header, chunk lengths and padding get fuzzed); anything else is
// wrapped into a well-formed GLB -- JSON chunk up to the first NUL byte, BIN
// chunk after it -- so the fuzzer also reaches the JSON and buffer checks.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz_common.h"

namespace {

void put32(std::vector<uint8_t>& out, uint32_t v) {
  uint8_t b[4];
  std::memcpy(b, &v, 4);
  out.insert(out.end(), b, b + 4);
}

std::vector<uint8_t> wrap(const uint8_t* data, size_t size) {
  const uint8_t* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const size_t json_size = nul ? static_cast<size_t>(nul - data) : size;
  std::vector<uint8_t> json(data, data + json_size);
  while (json.size() % 4 != 0) json.push_back(' ');
  std::vector<uint8_t> bin;
  if (nul) bin.assign(nul + 1, data + size);
  while (bin.size() % 4 != 0) bin.push_back(0);
  std::vector<uint8_t> out = {'g', 'l', 'T', 'F'};
  put32(out, 2);
  put32(out, static_cast<uint32_t>(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size())));
  put32(out, static_cast<uint32_t>(json.size()));
  put32(out, 0x4E4F534A);  // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  if (!bin.empty()) {
    put32(out, static_cast<uint32_t>(bin.size()));
    put32(out, 0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tessera;
  std::vector<uint8_t> bytes;
  if (size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
    bytes.assign(data, data + size);
  } else {
    bytes = wrap(data, size);
  }
  Expected<LoadedScene> loaded = loadGltfFromMemory(bytes.data(), bytes.size(), "fuzz.glb",
                                                    fuzz::scratchFolder(), fuzz::fuzzLoadOptions());
  if (loaded) fuzz::renderSmall(loaded->scene);
  return 0;
}

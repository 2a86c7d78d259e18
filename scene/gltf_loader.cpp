// glTF 2.0 -> Scene, following shared SCENES.md.
//
// tinygltf parses the JSON and loads the buffers, except for the nodes and
// KHR_lights_punctual lights of a file where they dominate: those are read
// from the text straight into compact records (gltf_fast_parse.h), with
// tinygltf's meaning, and tinygltf parses the rest. Everything it leaves
// unchecked (accessor and bufferView bounds, index ranges, node cycles, the
// shapes of extras) is checked here, so bad input gives an Error naming the
// file and the JSON path, never a crash. tinygltf's Value::Get asserts on the
// wrong type, so every Get below is guarded by IsObject/IsArray/IsNumber/Has.
//
// tinygltf never touches the file system itself: the scene file is read
// here, and its FsCallbacks are ours (PathPolicy, size limits, and no
// wordexp path expansion -- CVE-2022-3008).
#include <tessera/gltf.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <sstream>
#include <system_error>

#include "core/memory_budget.h"
#include "scene/gltf_builder.h"
#include "scene/gltf_fast_parse.h"
#include "scene/gltf_load_path.h"

static_assert(std::endian::native == std::endian::little,
              "glTF buffers are little-endian and are read with memcpy");

namespace tessera::gltf {
namespace {

std::string trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

// tinygltf's messages are newline-separated; ours are one line each.
std::vector<std::string> messageLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    line = trim(line);
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

std::string oneLine(const std::string& text) {
  std::string out;
  for (const std::string& line : messageLines(text)) {
    if (!out.empty()) out += "; ";
    out += line;
  }
  return out;
}

}  // namespace

// tinygltf looks a URI up as JoinPath(base, uri) and then as "./" + uri (the
// working directory). The first becomes the policy's canonical path; the
// second, and anything refused, becomes "" so FileExists says no.
std::string expandFilePath(const std::string& joined, void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  if (joined.size() <= ctx.base.size() || joined.compare(0, ctx.base.size(), ctx.base) != 0)
    return "";
  const std::string uri = joined.substr(ctx.base.size());
  Expected<std::filesystem::path> resolved = ctx.policy->resolve(uri);
  if (!resolved) {
    ctx.refuse(ErrorKind::Scene, resolved.error().message);
    return "";
  }
  return resolved->string();
}

bool fileExists(const std::string& path, void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  if (path.empty()) return false;
  std::error_code ec;
  return ctx.policy->allows(std::filesystem::path(path)) &&
         std::filesystem::is_regular_file(path, ec);
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  // Checked again: the path comes from expandFilePath, but a link may have
  // been swapped in between.
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::canonical(path, ec);
  if (ec || !ctx.policy->allows(canonical)) {
    ctx.refuse(ErrorKind::Scene, path + " is outside the scene's folder");
    if (err) *err = "refused";
    return false;
  }
  Expected<std::vector<unsigned char>> bytes =
      readFileLimited(canonical, std::min(ctx.max_file_bytes, ctx.budget_left));
  if (!bytes) {
    ctx.refuse(bytes.error().kind, bytes.error().message + " (read for " + ctx.file + ")");
    if (err) *err = bytes.error().message;
    return false;
  }
  ctx.budget_left -= bytes->size();
  *out = std::move(*bytes);
  return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err = "tessera never writes through the scene loader";
  return false;
}

uint32_t bigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

// Width and height from a PNG (IHDR) or baseline/progressive JPEG (SOFn)
// header, without decoding; nullopt for anything else.
std::optional<std::pair<uint32_t, uint32_t>> imageDimensions(const unsigned char* p, size_t n) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n >= 24 && std::memcmp(p, kPng, 8) == 0 && std::memcmp(p + 12, "IHDR", 4) == 0)
    return std::make_pair(bigEndian32(p + 16), bigEndian32(p + 20));
  if (n >= 4 && p[0] == 0xFF && p[1] == 0xD8) {
    size_t i = 2;
    while (i + 9 <= n) {
      if (p[i] != 0xFF) return std::nullopt;
      const unsigned char marker = p[i + 1];
      if (marker == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      const size_t length = (size_t{p[i + 2]} << 8) | p[i + 3];
      const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                       marker != 0xCC;
      if (sof) {
        const uint32_t h = (uint32_t{p[i + 5]} << 8) | p[i + 6];
        const uint32_t w = (uint32_t{p[i + 7]} << 8) | p[i + 8];
        return std::make_pair(w, h);
      }
      if (length < 2) return std::nullopt;
      i += 2 + length;
    }
  }
  return std::nullopt;
}

// tinygltf's image callback. Nothing is decoded here: an image whose header
// asks for more than the pixel limit is refused at once, and the encoded
// bytes of a URI image are kept (in Image::image) so that SceneBuilder
// decodes only the images that textures use, once each, through
// core/image_decode.h. Images inside a bufferView are checked after
// validation (SceneBuilder::checkImages): tinygltf hands their bytes over
// without checking the view's range.
bool checkImageWithoutDecoding(tinygltf::Image* image, const int index, std::string* err,
                               std::string*, int, int, const unsigned char* bytes, int size,
                               void* user) {
  auto& ctx = *static_cast<LoadContext*>(user);
  if (image->bufferView >= 0 || bytes == nullptr || size <= 0) return true;
  const auto dims = imageDimensions(bytes, static_cast<size_t>(size));
  if (dims && uint64_t{dims->first} * dims->second > ctx.max_image_pixels) {
    ctx.refuse(ErrorKind::Resource,
               "images[" + std::to_string(index) + "] is " + std::to_string(dims->first) + "x" +
                   std::to_string(dims->second) + " pixels, over the limit of " +
                   std::to_string(ctx.max_image_pixels));
    if (err) *err += "image too large\n";
    return false;
  }
  image->image.assign(bytes, bytes + size);
  image->width = image->height = -1;  // encoded, not decoded
  image->as_is = true;
  return true;
}

}  // namespace tessera::gltf

namespace tessera::gltf {
namespace {

// One run of tinygltf over a document, with its own LoadContext.
struct TinygltfRun {
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  LoadContext ctx;
};

// A binary glTF whose JSON chunk is `json` (the BIN chunk and anything after
// it copied from the original): what tinygltf reads on the fast path. The
// JSON is padded with spaces so that its chunk ends where the original's
// did modulo 4 (tinygltf complains about a misaligned end; that complaint
// stays as it was).
std::vector<unsigned char> binaryWithJson(const unsigned char* data, size_t size,
                                          uint32_t json_length, const std::string& json) {
  const size_t bin_from = 20 + size_t{json_length};
  const size_t shrink = json_length - json.size();  // json is never longer
  std::vector<unsigned char> out(size - shrink);
  uint32_t length = 0;
  std::memcpy(&length, data + 8, 4);
  length -= static_cast<uint32_t>(shrink);
  const uint32_t new_json_length = static_cast<uint32_t>(json.size());
  std::memcpy(out.data(), data, 8);  // magic and version
  std::memcpy(out.data() + 8, &length, 4);
  std::memcpy(out.data() + 12, &new_json_length, 4);
  std::memcpy(out.data() + 16, data + 16, 4);  // the chunk type "JSON"
  std::memcpy(out.data() + 20, json.data(), json.size());
  if (size > bin_from) std::memcpy(out.data() + 20 + json.size(), data + bin_from, size - bin_from);
  return out;
}

}  // namespace

Expected<LoadedScene> loadGltfFromMemoryUsing(NodeParsing parsing, const unsigned char* data,
                                              size_t size, const std::string& name,
                                              const std::filesystem::path& folder,
                                              const LoadOptions& options,
                                              FileBytes* release_after_parse) {
  const std::string& file = name;
  auto fail = [&](const std::string& problem) {
    return makeError(ErrorKind::Scene, file + ": " + problem);
  };
  const uint64_t budget = resolveMemoryBudget(options.memory_budget);
  std::string extension = std::filesystem::path(name).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });

  // The content decides, not the extension: a .glb starts with "glTF".
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  if (size < 4 && extension == ".glb") return fail("truncated: too short for a binary glTF file");
  const unsigned char first = size > 0 ? data[0] : 0;
  const bool looks_like_json = first == '{' || first == ' ' || first == '\n' || first == '\r' ||
                               first == '\t' || first == 0xEF;  // UTF-8 BOM
  if (!binary && extension == ".glb" && !looks_like_json)
    return fail("not a binary glTF file (the first 4 bytes are not the magic \"glTF\")");
  if (size == 0) return fail("the file is empty");
  // tinygltf takes an unsigned int size; GLB cannot address more anyway.
  if (size > UINT32_MAX) return makeError(ErrorKind::Resource, file + ": larger than 4 GiB");

  uint64_t json_bytes = size;
  uint32_t json_length = 0;
  if (binary) {
    // The 12-byte header and the JSON chunk's 8-byte header (glTF 2.0 4.4).
    if (size < 20)
      return fail("truncated: " + std::to_string(size) +
                  " bytes, too short for the 20-byte binary glTF header");
    uint32_t version = 0, length = 0;
    std::memcpy(&version, data + 4, 4);
    std::memcpy(&length, data + 8, 4);
    std::memcpy(&json_length, data + 12, 4);
    if (version != 2)
      return fail("binary glTF version " + std::to_string(version) + "; only version 2 is supported");
    if (length > size)
      return fail("truncated: the header says " + std::to_string(length) + " bytes, the file has " +
                  std::to_string(size));
    if (length < 20 || uint64_t{json_length} + 20 > length)
      return fail("the binary glTF header's length " + std::to_string(length) +
                  " does not hold its JSON chunk of " + std::to_string(json_length) + " bytes");
    json_bytes = json_length;
  }
  // The parsed JSON and the buffers decoded from it are held at once.
  const uint64_t held = json_bytes * kJsonBytesFactor + size;
  if (json_bytes > budget / kJsonBytesFactor || held > budget)
    return makeError(ErrorKind::Resource,
                     file + ": " + std::to_string(json_bytes) +
                         " bytes of JSON would need about " + std::to_string(held >> 20) +
                         " MiB to parse, over the memory budget of " +
                         std::to_string(budget >> 20) + " MiB");

  std::error_code ec;
  std::filesystem::path base = std::filesystem::absolute(folder.empty() ? "." : folder, ec);
  if (ec) return fail("cannot resolve the scene's folder: " + ec.message());
  const PathPolicy policy(base, options.allowed_paths);
  std::string base_dir = base.string();
  if (base_dir.empty() || base_dir.back() != '/') base_dir += '/';

  // tinygltf over one document (the file, or the file with its nodes and
  // lights taken out).
  auto runTinygltf = [&](const unsigned char* bytes, size_t n, TinygltfRun& run) {
    run.ctx.file = file;
    run.ctx.policy = &policy;
    run.ctx.base = base_dir;
    run.ctx.max_file_bytes = options.max_file_bytes;
    run.ctx.budget_left = budget - held;
    run.ctx.max_image_pixels = options.max_image_pixels;
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(&checkImageWithoutDecoding, &run.ctx);
    gltf.SetFsCallbacks(tinygltf::FsCallbacks{&fileExists, &expandFilePath, &readWholeFile,
                                              &writeWholeFile, &run.ctx});
    const unsigned int length = static_cast<unsigned int>(n);
    // tinygltf's base_dir is joined to URIs as text; the trailing '/' is kept
    // so that the prefix expandFilePath strips is exactly ctx.base.
    run.ok = binary ? gltf.LoadBinaryFromMemory(&run.model, &run.err, &run.warn, bytes, length,
                                                run.ctx.base)
                    : gltf.LoadASCIIFromString(&run.model, &run.err, &run.warn,
                                               reinterpret_cast<const char*>(bytes), length,
                                               run.ctx.base);
  };

  try {
    // The fast path (scene/gltf_fast_parse.h): nodes and lights read here,
    // the rest by tinygltf. It copies the rest of the document (and a GLB's
    // BIN chunk), so by default it is taken when what it reads itself is at
    // least a quarter of what it copies: tinygltf would have held the arrays
    // it reads at many times their size.
    FastParse fast;
    bool use_fast = false;
    const char* json = reinterpret_cast<const char*>(binary ? data + 20 : data);
    const size_t json_size = binary ? json_length : size;
    if (parsing != NodeParsing::Generic && readNodesAndLights(json, json_size, fast)) {
      const size_t cut = fast.cutBytes();
      const size_t copied = json_size - cut + (binary ? size - 20 - json_size : 0);
      use_fast = parsing == NodeParsing::Fast || cut >= copied / 4;
    }
    if (!use_fast) fast = FastParse{};  // what it read, if anything, is not used
    auto run = std::make_unique<TinygltfRun>();
    if (use_fast) {
      try {
        if (binary) {
          std::string reduced = reducedText(json, json_size, fast.cuts);
          reduced.append((json_size - reduced.size()) % 4, ' ');
          const std::vector<unsigned char> glb = binaryWithJson(data, size, json_length, reduced);
          runTinygltf(glb.data(), glb.size(), *run);
        } else {
          const std::string reduced = reducedText(json, json_size, fast.cuts);
          runTinygltf(reinterpret_cast<const unsigned char*>(reduced.data()), reduced.size(), *run);
        }
      } catch (const std::exception&) {
        run->ok = false;
      }
      // Whatever went wrong, tinygltf reads the whole file and says what as before.
      if (!run->ok || run->ctx.refusal) {
        use_fast = false;
        fast = FastParse{};
        run = std::make_unique<TinygltfRun>();
      }
    }
    if (!use_fast) runTinygltf(data, size, *run);
    // The file's bytes are no longer needed (tinygltf copied the buffers).
    if (release_after_parse) release_after_parse->release();
    tinygltf::Model& model = run->model;
    const std::string& err = run->err;
    const std::string& warn = run->warn;
    // Our own refusals (a path outside the folder, a size limit) say more
    // than what tinygltf makes of them.
    if (run->ctx.refusal) return *run->ctx.refusal;
    if (!run->ok) {
      const std::string detail = oneLine(err.empty() ? warn : err);
      return fail(detail.empty() ? std::string("tinygltf could not parse the file") : detail);
    }
    // tinygltf only warns about image files it cannot find; SCENES.md refuses them.
    if (warn.find("Failed to load external 'uri' for image") != std::string::npos)
      return fail(oneLine(warn));

    LoadedScene loaded;
    // On success tinygltf's err may still hold non-fatal complaints.
    for (const std::string& line : messageLines(err)) loaded.warnings.push_back(file + ": " + line);
    for (const std::string& line : messageLines(warn))
      loaded.warnings.push_back(file + ": " + line);

    GltfRecords records = std::move(fast.records);
    if (!fast.has_nodes) addNodeRecords(model, records);
    if (!fast.has_lights) addLightRecords(model, records);
    // Read through the records from here on.
    std::vector<tinygltf::Node>().swap(model.nodes);
    std::vector<tinygltf::Light>().swap(model.lights);

    SceneBuilder builder(file, model, records, loaded.warnings, options.max_image_pixels,
                         run->ctx.budget_left);
    if (Status s = builder.build(options, std::filesystem::path(name).stem().string(),
                                 loaded.scene);
        !s.ok())
      return s.error();
    return loaded;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorKind::Resource, file + ": out of memory while loading");
  } catch (const std::exception& e) {
    // tinygltf and its JSON parser may throw on malformed input.
    return fail(oneLine(e.what()));
  }
}

}  // namespace tessera::gltf

namespace tessera {

Expected<LoadedScene> loadGltfFromMemory(const unsigned char* data, size_t size,
                                         const std::string& name,
                                         const std::filesystem::path& folder,
                                         const LoadOptions& options) {
  return gltf::loadGltfFromMemoryUsing(gltf::NodeParsing::Auto, data, size, name, folder,
                                       options, nullptr);
}

Expected<LoadedScene> loadGltf(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  const uint64_t budget = resolveMemoryBudget(options.memory_budget);
  Expected<gltf::FileBytes> bytes =
      gltf::readFileToHugePages(path, std::min(options.max_file_bytes, budget));
  if (!bytes) return bytes.error();
  // The bytes go once tinygltf is done with them, before the Scene is built.
  return gltf::loadGltfFromMemoryUsing(gltf::NodeParsing::Auto, bytes->data.get(), bytes->size,
                                       file, path.parent_path(), options, &*bytes);
}

}  // namespace tessera

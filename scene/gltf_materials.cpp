// Materials (extras.phong and the metallic-roughness mapping) and their
// textures (decoded images, samplers, KHR_texture_transform).
#include "scene/gltf_builder.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <memory>
#include <utility>

namespace tessera::gltf {

// The metallic-roughness mapping of SCENES.md "Materials".
// (core/material.h's mapMetallicRoughness, which the resolve stage also uses
// per pixel for textured materials, so both agree bit for bit.)
Material fromMetallicRoughness(Vec3 base, double metallic, double roughness, Vec3 emission) {
  const PhongCoefficients c = mapMetallicRoughness(base, static_cast<float>(metallic),
                                                   static_cast<float>(roughness));
  Material out;
  out.diffuse = c.kd;
  out.specular = c.ks;
  out.ambient = c.ka;
  out.emission = emission;
  out.shininess = c.shininess;
  out.metallic = static_cast<float>(metallic);
  out.roughness = static_cast<float>(roughness);
  return out;
}

Status SceneBuilder::phongObject(const Value& extras, const std::string& path,
                                 const Value*& phong) const {
  phong = nullptr;
  // extras may be any JSON value; only an object can carry "phong".
  if (!extras.IsObject() || !extras.Has("phong")) return {};
  const Value& value = extras.Get("phong");
  if (!value.IsObject()) return fail(path + ".extras.phong must be a JSON object");
  phong = &value;
  return {};
}

Status SceneBuilder::readTriple(const Value& phong, const char* key, const std::string& path,
                                std::optional<Vec3>& out) const {
  out.reset();
  if (!phong.Has(key)) return {};
  const Value& value = phong.Get(key);
  auto bad = [&] {  // built for the error only: every light may have extras
    return fail(path + ".extras.phong." + key + " must be an array of 3 finite numbers");
  };
  if (!value.IsArray() || value.ArrayLen() != 3) return bad();
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const Value& e = value.Get(k);
    if (!e.IsNumber() || !finiteFloat(e.GetNumberAsDouble())) return bad();
    v[k] = static_cast<float>(e.GetNumberAsDouble());
  }
  out = v;
  return {};
}

Status SceneBuilder::readNumber(const Value& phong, const char* key, const std::string& path,
                                std::optional<double>& out) const {
  out.reset();
  if (!phong.Has(key)) return {};
  const Value& value = phong.Get(key);
  if (!value.IsNumber() || !finiteFloat(value.GetNumberAsDouble()))
    return fail(path + ".extras.phong." + key + " must be a finite number");
  out = value.GetNumberAsDouble();
  return {};
}

std::string SceneBuilder::imageWhat(size_t image_index) const {
  return file_ + ": " + indexed("images", image_index);
}

std::string SceneBuilder::textureName(size_t image_index) const {
  const tinygltf::Image& source = model_.images[image_index];
  return source.name.empty() ? source.uri : source.name;
}

// The image's encoded bytes: its bufferView's (in range: checkIndices
// checked the view), or those checkImageWithoutDecoding kept for a uri.
bool SceneBuilder::imageBytes(size_t image_index, const unsigned char*& bytes,
                              size_t& size) const {
  const tinygltf::Image& image = model_.images[image_index];
  bytes = nullptr;
  size = 0;
  if (image.bufferView >= 0) {
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<size_t>(image.bufferView)];
    bytes = model_.buffers[static_cast<size_t>(view.buffer)].data.data() + view.byteOffset;
    size = view.byteLength;
  } else if (image.as_is) {
    bytes = image.image.data();
    size = image.image.size();
  }
  return bytes != nullptr && size != 0;
}

// The images the materials' four texture slots name, decoded and made into
// mip chains on the loading thread's arena, each image and each (image,
// colour space) a task: a model's textures (DamagedHelmet's five 2048^2
// JPEGs) took most of its load on one thread. Only when their decoded sizes
// (from the headers) and mip chains fit in the memory budget that is left;
// otherwise, and for an image whose header cannot be read, the sequential
// path below decodes and reports. Decoding and mip making are deterministic,
// so the scene is the same either way.
void SceneBuilder::decodeTexturesAhead() {
  const size_t image_count = model_.images.size();
  images_ahead_.assign(image_count, std::nullopt);
  textures_ahead_.assign(image_count, {});
  std::vector<std::array<bool, 2>> wanted(image_count, {false, false});
  auto want = [&](const tinygltf::TextureInfo& info, ColorSpace space) {
    const int texture = info.index;
    // textureRef skips sets past TEXCOORD_1 (KHR_texture_transform may
    // override the set: then the ahead work is freed unused).
    if (info.texCoord < 0 || info.texCoord > 1) return;
    if (texture < 0 || static_cast<size_t>(texture) >= model_.textures.size()) return;
    const int source = model_.textures[static_cast<size_t>(texture)].source;
    if (source < 0 || static_cast<size_t>(source) >= image_count) return;
    wanted[static_cast<size_t>(source)][space == ColorSpace::Srgb ? 1 : 0] = true;
  };
  for (const tinygltf::Material& m : model_.materials) {  // convertMaterial's slots
    want(m.pbrMetallicRoughness.baseColorTexture, ColorSpace::Srgb);
    want(m.pbrMetallicRoughness.metallicRoughnessTexture, ColorSpace::Linear);
    want(m.emissiveTexture, ColorSpace::Srgb);
    tinygltf::TextureInfo normal;
    normal.index = m.normalTexture.index;
    normal.texCoord = m.normalTexture.texCoord;
    want(normal, ColorSpace::Linear);
  }
  std::vector<size_t> images;
  std::vector<std::pair<size_t, int>> chains;  // (image, [1] sRGB)
  uint64_t bytes_needed = 0;
  for (size_t i = 0; i < image_count; ++i) {
    if (!wanted[i][0] && !wanted[i][1]) continue;
    const unsigned char* bytes = nullptr;
    size_t size = 0;
    if (!imageBytes(i, bytes, size)) continue;
    const auto dims = imageDimensions(bytes, size);
    if (!dims || dims->first == 0 || dims->second == 0) continue;
    if (uint64_t{dims->first} * dims->second > max_image_pixels_) continue;
    images.push_back(i);
    // The pixels, and while decoding stb_image's own buffer and a JPEG's
    // component planes, up to about as much again each: all images may be
    // decoding at once.
    bytes_needed += 3 * (uint64_t{dims->first} * dims->second * 4);
    for (int srgb : {0, 1}) {
      if (!wanted[i][size_t(srgb)]) continue;
      chains.emplace_back(i, srgb);
      bytes_needed += textureBytes(int(dims->first), int(dims->second));
    }
  }
  if (chains.size() < 2 || bytes_needed > budget_left_) return;
  tbb::parallel_for(size_t(0), images.size(), [&](size_t k) {
    const size_t i = images[k];
    const unsigned char* bytes = nullptr;
    size_t size = 0;
    imageBytes(i, bytes, size);
    images_ahead_[i] = decodeImage(bytes, size, max_image_pixels_, imageWhat(i));
  });
  tbb::parallel_for(size_t(0), chains.size(), [&](size_t k) {
    const auto [i, srgb] = chains[k];
    const Expected<DecodedImage>& image = *images_ahead_[i];
    if (!image) return;
    textures_ahead_[i][size_t(srgb)] = std::make_shared<const Texture>(
        makeTexture(image->rgba.data(), image->width, image->height,
                    srgb ? ColorSpace::Srgb : ColorSpace::Linear, textureName(i)));
  });
}

// The image's pixels, decoded on first use (core/image_decode.h) and kept
// for the other textures and colour spaces that use it.
Status SceneBuilder::decodedImage(size_t image_index, const DecodedImage*& out) {
  std::optional<DecodedImage>& slot = images_[image_index];
  if (!slot) {
    const std::string what = imageWhat(image_index);
    std::optional<Expected<DecodedImage>>& ahead = images_ahead_[image_index];
    Expected<DecodedImage> decoded = [&]() -> Expected<DecodedImage> {
      if (ahead) return std::move(*std::exchange(ahead, std::nullopt));
      const unsigned char* bytes = nullptr;
      size_t size = 0;
      if (!imageBytes(image_index, bytes, size))
        return makeError(ErrorKind::Scene,
                         what + " has no image data (neither a uri nor a bufferView)");
      return decodeImage(bytes, size, max_image_pixels_, what);
    }();
    if (!decoded) return decoded.error();
    if (decoded->rgba.size() > budget_left_)
      return makeError(ErrorKind::Resource, what + " needs " +
                                                std::to_string(decoded->rgba.size() >> 20) +
                                                " MiB decoded, over the memory budget left");
    budget_left_ -= decoded->rgba.size();
    slot = std::move(*decoded);
  }
  out = &*slot;
  return {};
}

Status SceneBuilder::textureOf(size_t image_index, ColorSpace space, int32_t& out) {
  int32_t& cached = texture_of_image_[image_index][space == ColorSpace::Srgb ? 1 : 0];
  if (cached < 0) {
    const DecodedImage* image = nullptr;
    if (Status s = decodedImage(image_index, image); !s.ok()) return s;
    const uint64_t bytes = textureBytes(image->width, image->height);
    if (bytes > budget_left_)
      return makeError(ErrorKind::Resource,
                       file_ + ": " + indexed("images", image_index) + "'s mip chain needs " +
                           std::to_string(bytes >> 20) + " MiB, over the memory budget left");
    budget_left_ -= bytes;
    cached = static_cast<int32_t>(scene_.textures.size());
    std::shared_ptr<const Texture>& ahead =
        textures_ahead_[image_index][space == ColorSpace::Srgb ? 1 : 0];
    scene_.textures.push_back(
        ahead ? std::move(ahead)
              : std::make_shared<const Texture>(makeTexture(image->rgba.data(), image->width,
                                                            image->height, space,
                                                            textureName(image_index))));
  }
  out = cached;
  return {};
}

Status SceneBuilder::textureRef(const tinygltf::TextureInfo& info, const std::string& path,
                                ColorSpace space, TextureRef& out) {
  return textureRef(info.index, info.texCoord, info.extensions, path, space, out);
}

// A material's textureInfo: its texture's image (decoded once) and sampler,
// the texcoord set and KHR_texture_transform.
Status SceneBuilder::textureRef(int index, int texcoord, const tinygltf::ExtensionMap& extensions,
                                const std::string& path, ColorSpace space, TextureRef& out) {
  out = TextureRef{};
  if (index < 0) return {};
  const tinygltf::Texture& texture = model_.textures[static_cast<size_t>(index)];
  const std::string texture_path = indexed("textures", static_cast<size_t>(index));
  UvTransform transform;
  const auto ext = extensions.find("KHR_texture_transform");
  if (ext != extensions.end()) {
    const Value& t = ext->second;
    const std::string ext_path = path + ".extensions.KHR_texture_transform";
    if (!t.IsObject()) return fail(ext_path + " must be a JSON object");
    auto pair = [&](const char* key, Vec2& v) -> Status {
      if (!t.Has(key)) return {};
      const Value& a = t.Get(key);
      if (!a.IsArray() || a.ArrayLen() != 2 || !a.Get(0).IsNumber() || !a.Get(1).IsNumber() ||
          !finiteFloat(a.Get(0).GetNumberAsDouble()) || !finiteFloat(a.Get(1).GetNumberAsDouble()))
        return fail(ext_path + "." + key + " must be an array of 2 finite numbers");
      v = Vec2(static_cast<float>(a.Get(0).GetNumberAsDouble()),
               static_cast<float>(a.Get(1).GetNumberAsDouble()));
      return {};
    };
    if (Status s = pair("offset", transform.offset); !s.ok()) return s;
    if (Status s = pair("scale", transform.scale); !s.ok()) return s;
    if (t.Has("rotation")) {
      const Value& r = t.Get("rotation");
      if (!r.IsNumber() || !finiteFloat(r.GetNumberAsDouble()))
        return fail(ext_path + ".rotation must be a finite number");
      transform.rotation = static_cast<float>(r.GetNumberAsDouble());
    }
    if (t.Has("texCoord")) {  // overrides the textureInfo's own
      const Value& c = t.Get("texCoord");
      if (!c.IsNumber() || c.GetNumberAsDouble() < 0.0 ||
          c.GetNumberAsDouble() != std::floor(c.GetNumberAsDouble()))
        return fail(ext_path + ".texCoord must be an integer >= 0");
      texcoord = static_cast<int>(std::min(c.GetNumberAsDouble(), 1e6));
    }
  }
  if (texcoord < 0) return fail(path + ".texCoord must be >= 0");
  if (texcoord > 1) {
    warn(path + " uses TEXCOORD_" + std::to_string(texcoord) +
         "; only TEXCOORD_0 and TEXCOORD_1 are read, so the texture is ignored");
    return {};
  }
  if (texture.source < 0) {
    warn(texture_path + " has no image in a format Tessera reads (PNG, JPEG); it is ignored");
    return {};
  }
  Sampler sampler;
  if (texture.sampler >= 0) {
    const tinygltf::Sampler& source = model_.samplers[static_cast<size_t>(texture.sampler)];
    const std::string sampler_path = indexed("samplers", static_cast<size_t>(texture.sampler));
    auto wrap = [&](int mode, const char* field, Wrap& w) -> Status {
      switch (mode) {
        case TINYGLTF_TEXTURE_WRAP_REPEAT: w = Wrap::Repeat; return {};
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: w = Wrap::ClampToEdge; return {};
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: w = Wrap::MirroredRepeat; return {};
        default:
          return fail(sampler_path + "." + field + " " + std::to_string(mode) +
                      " is not 10497, 33071 or 33648");
      }
    };
    if (Status s = wrap(source.wrapS, "wrapS", sampler.wrap_s); !s.ok()) return s;
    if (Status s = wrap(source.wrapT, "wrapT", sampler.wrap_t); !s.ok()) return s;
    switch (source.magFilter) {
      case -1:
      case TINYGLTF_TEXTURE_FILTER_LINEAR: sampler.mag = Filter::Linear; break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST: sampler.mag = Filter::Nearest; break;
      default:
        return fail(sampler_path + ".magFilter " + std::to_string(source.magFilter) +
                    " is not 9728 or 9729");
    }
    // An absent minFilter gets trilinear filtering (SCENES.md).
    switch (source.minFilter) {
      case -1:
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
        sampler = Sampler{sampler.wrap_s, sampler.wrap_t, sampler.mag, Filter::Linear, true,
                          Filter::Linear};
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST:
        sampler.min = Filter::Nearest;
        sampler.mipmaps = false;
        break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR:
        sampler.min = Filter::Linear;
        sampler.mipmaps = false;
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        sampler.min = Filter::Nearest;
        sampler.mip = Filter::Nearest;
        break;
      case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
        sampler.min = Filter::Linear;
        sampler.mip = Filter::Nearest;
        break;
      case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
        sampler.min = Filter::Nearest;
        sampler.mip = Filter::Linear;
        break;
      default:
        return fail(sampler_path + ".minFilter " + std::to_string(source.minFilter) +
                    " is not a glTF filter (9728, 9729, 9984..9987)");
    }
  }
  if (Status s = textureOf(static_cast<size_t>(texture.source), space, out.texture); !s.ok())
    return s;
  out.texcoord = static_cast<uint8_t>(texcoord);
  out.sampler = sampler;
  out.transform = transform;
  return {};
}

Status SceneBuilder::convertMaterial(size_t index, Material& out) {
  const tinygltf::Material& source = model_.materials[index];
  const std::string path = indexed("materials", index);
  const tinygltf::PbrMetallicRoughness& pbr = source.pbrMetallicRoughness;

  Vec3 base(1.0f);
  float base_alpha = 1.0f;
  if (pbr.baseColorFactor.size() >= 3)
    base =
        Vec3(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
             static_cast<float>(pbr.baseColorFactor[2]));
  if (pbr.baseColorFactor.size() == 4) {
    if (!finiteFloat(pbr.baseColorFactor[3]))
      return fail(path + " has a factor that is not a finite number");
    base_alpha = static_cast<float>(pbr.baseColorFactor[3]);
  }
  Vec3 emission(0.0f);
  if (source.emissiveFactor.size() == 3)
    emission = Vec3(static_cast<float>(source.emissiveFactor[0]),
                    static_cast<float>(source.emissiveFactor[1]),
                    static_cast<float>(source.emissiveFactor[2]));
  if (!isFinite(base) || !isFinite(emission) || !finiteFloat(pbr.metallicFactor) ||
      !finiteFloat(pbr.roughnessFactor))
    return fail(path + " has a factor that is not a finite number");

  // KHR_materials_emissive_strength scales the emissive factor (and so the
  // texture) beyond 1.
  const auto strength = source.extensions.find("KHR_materials_emissive_strength");
  if (strength != source.extensions.end()) {
    const Value& v = strength->second;
    const std::string ext_path = path + ".extensions.KHR_materials_emissive_strength";
    if (!v.IsObject()) return fail(ext_path + " must be a JSON object");
    if (v.Has("emissiveStrength")) {
      const Value& e = v.Get("emissiveStrength");
      if (!e.IsNumber() || !finiteFloat(e.GetNumberAsDouble()) || e.GetNumberAsDouble() < 0.0)
        return fail(ext_path + ".emissiveStrength must be a finite number >= 0");
      emission *= static_cast<float>(e.GetNumberAsDouble());
      if (!isFinite(emission)) return fail(ext_path + ".emissiveStrength overflows the emission");
    }
  }
  out = fromMetallicRoughness(base, pbr.metallicFactor, pbr.roughnessFactor, emission);
  out.name = source.name;
  out.base_color = Vec4(base, base_alpha);
  if (Status s = textureRef(pbr.baseColorTexture, path + ".pbrMetallicRoughness.baseColorTexture",
                            ColorSpace::Srgb, out.base_color_texture);
      !s.ok())
    return s;
  if (Status s = textureRef(pbr.metallicRoughnessTexture,
                            path + ".pbrMetallicRoughness.metallicRoughnessTexture",
                            ColorSpace::Linear, out.metallic_roughness_texture);
      !s.ok())
    return s;
  if (Status s = textureRef(source.emissiveTexture, path + ".emissiveTexture", ColorSpace::Srgb,
                            out.emissive_texture);
      !s.ok())
    return s;
  if (Status s = textureRef(source.normalTexture.index, source.normalTexture.texCoord,
                            source.normalTexture.extensions, path + ".normalTexture",
                            ColorSpace::Linear, out.normal_texture);
      !s.ok())
    return s;
  if (!finiteFloat(source.normalTexture.scale))
    return fail(path + ".normalTexture.scale must be a finite number");
  out.normal_scale = static_cast<float>(source.normalTexture.scale);

  const Value* phong = nullptr;
  if (Status s = phongObject(source.extras, path, phong); !s.ok()) return s;
  if (phong != nullptr) {
    // Each field present overrides its own coefficient only.
    std::optional<Vec3> triple;
    const std::tuple<const char*, Vec3*, PhongField> fields[] = {
        {"ambient", &out.ambient, kPhongAmbient},
        {"diffuse", &out.diffuse, kPhongDiffuse},
        {"specular", &out.specular, kPhongSpecular},
        {"emission", &out.emission, kPhongEmission}};
    for (const auto& [key, target, bit] : fields) {
      if (Status s = readTriple(*phong, key, path, triple); !s.ok()) return s;
      if (triple) {
        *target = *triple;
        out.phong_fixed |= bit;
      }
    }
    std::optional<double> shininess;
    if (Status s = readNumber(*phong, "shininess", path, shininess); !s.ok()) return s;
    if (shininess) {
      if (*shininess < 0.0) return fail(path + ".extras.phong.shininess must be >= 0");
      out.shininess = static_cast<float>(*shininess);
      out.phong_fixed |= kPhongShininess;
    }
  }

  out.double_sided = source.doubleSided;
  if (source.alphaMode == "MASK") {
    out.alpha_mode = AlphaMode::Mask;
  } else if (source.alphaMode == "BLEND") {
    out.alpha_mode = AlphaMode::Blend;
    warn(path + " has alphaMode BLEND; Tessera draws it opaque");
  } else {
    if (source.alphaMode != "OPAQUE")
      warn(path + ".alphaMode \"" + source.alphaMode + "\" is unknown; using OPAQUE");
    out.alpha_mode = AlphaMode::Opaque;
  }
  if (!finiteFloat(source.alphaCutoff) || source.alphaCutoff < 0.0)
    return fail(path + ".alphaCutoff must be a finite number >= 0");
  out.alpha_cutoff = static_cast<float>(source.alphaCutoff);
  return {};
}

Status SceneBuilder::convertMaterials() {
  decodeTexturesAhead();
  scene_.materials.resize(model_.materials.size());
  Status converted;
  for (size_t i = 0; i < model_.materials.size() && converted.ok(); ++i)
    converted = convertMaterial(i, scene_.materials[i]);
  // What was decoded ahead and not taken (a slot skipped for its texCoord,
  // a load failing first) is freed now: the rest of the load's budget
  // counts only what the scene keeps.
  images_ahead_.clear();
  textures_ahead_.clear();
  return converted;
}

// glTF's default material (B = 1, m = 1, rho = 1), appended once when needed.
uint32_t SceneBuilder::defaultMaterial() {
  if (!default_material_) {
    Material m = fromMetallicRoughness(Vec3(1.0f), 1.0, 1.0, Vec3(0.0f));
    m.name = "default";
    default_material_ = static_cast<uint32_t>(scene_.materials.size());
    scene_.materials.push_back(std::move(m));
  }
  return *default_material_;
}

}  // namespace tessera::gltf

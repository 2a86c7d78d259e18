// KHR_lights_punctual lights and glTF cameras, placed by their nodes, and
// choosing one of the file's cameras.
#include "scene/gltf_builder.h"

#include <algorithm>
#include <span>

namespace tessera::gltf {

std::string lightTypeName(const std::string& type) { return "\"" + type + "\""; }

Status SceneBuilder::addLight(size_t node_index, const glm::dmat4& world) {
  const NodeRecord& node = records_.nodes[node_index];
  if (node.light_ref == LightRef::None) return {};
  // Paths are built for a message only: a file may have millions of lights.
  auto ext_path = [&] {
    return indexed("nodes", node_index) + ".extensions.KHR_lights_punctual";
  };
  if (node.light_ref != LightRef::Number) return fail(ext_path() + ".light must be a light index");
  const double light_index = node.light;
  if (!(light_index >= 0.0) || light_index != std::floor(light_index) ||
      light_index >= static_cast<double>(records_.lights.size()))
    return fail(ext_path() + ".light refers to light " + std::to_string(light_index) +
                ", which does not exist");
  const size_t l = static_cast<size_t>(light_index);
  const LightRecord& source = records_.lights[l];
  auto path = [&] { return indexed("extensions.KHR_lights_punctual.lights", l); };

  Light light;
  light.name = source.name.empty() ? node.name : source.name;
  if (source.type == "point") {
    light.type = LightType::Point;
  } else if (source.type == "spot") {
    light.type = LightType::Spot;
  } else if (source.type == "directional") {
    light.type = LightType::Distant;
  } else {
    warn(path() + " has unknown type " + lightTypeName(source.type) + "; it is skipped");
    return {};
  }

  Vec3 color(1.0f);  // tinygltf leaves `color` empty when the file omits it
  const std::span<const double> source_color = records_.of(source.color);
  if (!source_color.empty()) {
    if (source_color.size() != 3 || !finiteFloat(source_color[0]) ||
        !finiteFloat(source_color[1]) || !finiteFloat(source_color[2]))
      return fail(path() + ".color must be an array of 3 finite numbers");
    color = Vec3(static_cast<float>(source_color[0]), static_cast<float>(source_color[1]),
                 static_cast<float>(source_color[2]));
  }
  if (!finiteFloat(source.intensity) || source.intensity < 0.0)
    return fail(path() + ".intensity must be a finite number >= 0");
  light.ambient = Vec3(0.0f);
  light.diffuse = light.specular = color * static_cast<float>(source.intensity);

  if (light.type != LightType::Distant) {
    light.attenuation = Vec3(0.0f, 0.0f, 1.0f);  // inverse square
    if (!finiteFloat(source.range) || source.range < 0.0)
      return fail(path() + ".range must be a finite number > 0");
    light.range = source.range > 0.0 ? static_cast<float>(source.range) : kInfinity;
  }
  if (light.type == LightType::Spot) {
    const double inner = source.inner_cone;
    const double outer = source.outer_cone;
    const double half_pi = 0.5 * 3.14159265358979323846;
    if (!std::isfinite(inner) || !std::isfinite(outer) || inner < 0.0 || outer < 0.0 ||
        inner > half_pi || outer > half_pi)
      return fail(path() + ".spot cone angles must be finite and in [0, pi/2]");
    light.inner_cone = static_cast<float>(inner);
    light.outer_cone = static_cast<float>(outer);
  }

  light.position = Vec3(world[3]);
  // The light points down its node's local -Z.
  const glm::dvec3 axis(world * glm::dvec4(0.0, 0.0, -1.0, 0.0));
  const double axis_length = glm::length(axis);
  if (axis_length > 0.0 && std::isfinite(axis_length)) {
    light.direction = Vec3(axis / axis_length);
  } else if (light.type != LightType::Point) {
    return fail(indexed("nodes", node_index) + " has a transform that collapses the light's " +
                "direction to zero");
  }
  if (!isFinite(light.position)) return fail(indexed("nodes", node_index) + " is not finite");

  // extras.phong, judged as phongObject, readTriple and readNumber judge a
  // Value (gltf_records.h): the same fields override, the same errors.
  if (source.phong >= 0) {
    const LightPhong& phong = records_.phongs[static_cast<size_t>(source.phong)];
    const std::string light_path = path();
    if (phong.not_an_object) return fail(light_path + ".extras.phong must be a JSON object");
    auto triple = [&](const char* key, const PhongTriple& field, Vec3* target) -> Status {
      if (field.state == FieldState::Invalid)
        return fail(light_path + ".extras.phong." + key + " must be an array of 3 finite numbers");
      if (field.state == FieldState::Valid && target != nullptr)
        *target = Vec3(field.value[0], field.value[1], field.value[2]);
      return {};
    };
    if (Status s = triple("ambient", phong.ambient, &light.ambient); !s.ok()) return s;
    if (Status s = triple("diffuse", phong.diffuse, &light.diffuse); !s.ok()) return s;
    if (Status s = triple("specular", phong.specular, &light.specular); !s.ok()) return s;
    if (Status s = triple("attenuation", phong.attenuation, nullptr); !s.ok()) return s;
    if (phong.attenuation.state == FieldState::Valid) {
      const Vec3 abc(phong.attenuation.value[0], phong.attenuation.value[1],
                     phong.attenuation.value[2]);
      if (abc.x < 0.0f || abc.y < 0.0f || abc.z < 0.0f || maxComponent(abc) <= 0.0f)
        return fail(light_path + ".extras.phong.attenuation must be 3 numbers >= 0, not all zero");
      light.attenuation = abc;
    }
    if (phong.spot_exponent_state == FieldState::Invalid)
      return fail(light_path + ".extras.phong.spotExponent must be a finite number");
    if (phong.spot_exponent_state == FieldState::Valid) {
      if (phong.spot_exponent < 0.0)
        return fail(light_path + ".extras.phong.spotExponent must be >= 0");
      light.spot_exponent = static_cast<float>(phong.spot_exponent);
    }
  }
  scene_.lights.push_back(std::move(light));
  return {};
}

Status SceneBuilder::setCamera(size_t node_index, const glm::dmat4& world) {
  Camera camera;
  if (Status s = makeCamera(node_index, world, camera); !s.ok()) return s;
  scene_.camera = std::move(camera);
  return {};
}

Status SceneBuilder::makeCamera(size_t node_index, const glm::dmat4& world,
                                Camera& out) const {
  const NodeRecord& node = records_.nodes[node_index];
  const size_t c = static_cast<size_t>(node.camera);
  const tinygltf::Camera& source = model_.cameras[c];
  const std::string path = indexed("cameras", c);
  Camera camera;
  camera.name = source.name.empty() ? node.name : source.name;
  const double pi = 3.14159265358979323846;
  if (source.type == "perspective") {
    const tinygltf::PerspectiveCamera& p = source.perspective;
    camera.projection = ProjectionType::Perspective;
    if (!finiteFloat(p.yfov) || !(p.yfov > 0.0) || !(p.yfov < pi))
      return fail(path + ".perspective.yfov must be in (0, pi)");
    if (!finiteFloat(p.aspectRatio) || p.aspectRatio < 0.0)
      return fail(path + ".perspective.aspectRatio must be a finite number > 0");
    if (!finiteFloat(p.znear) || !(p.znear > 0.0))
      return fail(path + ".perspective.znear must be a finite number > 0");
    if (!finiteFloat(p.zfar) || p.zfar < 0.0 || (p.zfar > 0.0 && !(p.zfar > p.znear)))
      return fail(path + ".perspective.zfar must be a finite number > znear");
    camera.yfov = static_cast<float>(p.yfov);
    if (p.aspectRatio > 0.0) camera.aspect_ratio = static_cast<float>(p.aspectRatio);
    camera.znear = static_cast<float>(p.znear);
    // tinygltf stores an absent zfar as 0: the infinite projection.
    camera.zfar = p.zfar > 0.0 ? static_cast<float>(p.zfar) : kInfinity;
  } else if (source.type == "orthographic") {
    const tinygltf::OrthographicCamera& o = source.orthographic;
    camera.projection = ProjectionType::Orthographic;
    if (!finiteFloat(o.xmag) || !finiteFloat(o.ymag) || !(o.xmag > 0.0) || !(o.ymag > 0.0))
      return fail(path + ".orthographic.xmag and ymag must be finite numbers > 0");
    // An orthographic camera may have znear = 0; zfar is required.
    if (!finiteFloat(o.znear) || o.znear < 0.0)
      return fail(path + ".orthographic.znear must be a finite number >= 0");
    if (!finiteFloat(o.zfar) || !(o.zfar > o.znear))
      return fail(path + ".orthographic.zfar must be a finite number > znear");
    camera.xmag = static_cast<float>(o.xmag);
    camera.ymag = static_cast<float>(o.ymag);
    camera.znear = static_cast<float>(o.znear);
    camera.zfar = static_cast<float>(o.zfar);
  } else {
    return fail(path + ".type \"" + source.type + "\" is neither perspective nor orthographic");
  }
  camera.camera_to_world = Mat4(world);
  out = std::move(camera);
  return {};
}

}  // namespace tessera::gltf

namespace tessera {

Expected<Camera> selectCamera(const Scene& scene, const std::string& index_or_name) {
  const bool numeric = !index_or_name.empty() &&
                       std::all_of(index_or_name.begin(), index_or_name.end(),
                                   [](unsigned char c) { return std::isdigit(c) != 0; });
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    const bool match =
        numeric ? i < scene.camera_indices.size() &&
                      std::to_string(scene.camera_indices[i]) == index_or_name
                : scene.cameras[i].name == index_or_name;
    if (match) return scene.cameras[i];
  }
  std::string known;
  for (size_t i = 0; i < scene.cameras.size(); ++i) {
    if (!known.empty()) known += ", ";
    known += std::to_string(i < scene.camera_indices.size() ? scene.camera_indices[i] : -1) +
             " \"" + scene.cameras[i].name + "\"";
  }
  return makeError(ErrorKind::Usage,
                   "no camera " + std::string(numeric ? "" : "named ") + "\"" + index_or_name +
                       "\" in the scene (" +
                       (known.empty() ? std::string("it has no cameras") : "it has " + known) +
                       "; \"default\" frames the scene)");
}

}  // namespace tessera

// A camera as glTF describes it: perspective (yfov, optional aspect ratio,
// znear, optional zfar) or orthographic (xmag, ymag, znear, zfar), placed by
// its node's world matrix. View space is right-handed, looking down -Z.
//
// The projection's aspect is always the image's (docs/scene-conventions.md): yfov (or ymag)
// is kept and the horizontal extent follows the image.
#pragma once

#include <optional>
#include <string>

#include <tessera/math.h>

namespace tessera {

enum class ProjectionType { Perspective, Orthographic };

struct Camera {
  std::string name;
  ProjectionType projection = ProjectionType::Perspective;
  float yfov = 0.7853981634f;  // radians (perspective)
  std::optional<float> aspect_ratio;  // width/height from the file (perspective)
  float xmag = 1.0f, ymag = 1.0f;  // half extents (orthographic)
  float znear = 0.1f;
  float zfar = kInfinity;  // infinity: the infinite perspective projection
  Mat4 camera_to_world{1.0f};  // the camera node's world matrix (no scale expected)

  Vec3 eye() const { return Vec3(camera_to_world[3]); }
  Vec3 forward() const { return glm::normalize(-Vec3(camera_to_world[2])); }
  Vec3 up() const { return glm::normalize(Vec3(camera_to_world[1])); }
  Vec3 right() const { return glm::normalize(Vec3(camera_to_world[0])); }
};

}  // namespace tessera

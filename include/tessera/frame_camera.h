// The camera of one frame: a glTF camera (or the default framing of
// docs/scene-conventions.md) fixed to an image size, with the matrices and primary rays the
// stages share.
//
// Clip space convention. Tessera keeps glTF's camera (right-handed view
// space looking down -Z, x and y as OpenGL's projection), but stores depth
// as *reversed Z in [0, 1]*: clip.z = 1*w at the near plane and 0 at the far
// plane (or at infinity for the infinite projection). Float depth then has
// nearly constant relative precision over the whole range. The near plane is
// clip.z <= clip.w, the far plane clip.z >= 0.
#pragma once

#include <optional>

#include <tessera/camera.h>
#include <tessera/error.h>
#include <tessera/math.h>
#include <tessera/scene.h>

namespace tessera {

struct Ray {
  DVec3 origin;
  DVec3 direction;  // unit
};

struct FrameCamera {
  Camera camera;
  int width = 0, height = 0;
  Mat4 world_to_view{1.0f};
  Mat4 view_to_clip{1.0f};   // reversed-Z projection (see above)
  Mat4 world_to_clip{1.0f};
  Vec3 eye{0.0f}, forward{0.0f, 0.0f, -1.0f}, up{0.0f, 1.0f, 0.0f}, right{1.0f, 0.0f, 0.0f};
  // Half extents of the image plane: at view distance 1 for perspective,
  // in world units for orthographic.
  double half_width = 1.0, half_height = 1.0;

  // The ray through screen point (sx, sy) in pixels, y down (pixel centres at +0.5).
  Ray primaryRay(double sx, double sy) const;
  // Unit direction from world point p toward the eye (docs/shading-model.md's v).
  // Inline: the lighting pass asks once per pixel.
  Vec3 viewDirection(const Vec3& p) const {
    if (camera.projection == ProjectionType::Orthographic) return -forward;
    return glm::normalize(eye - p);
  }
  // -z_view of a world point: positive in front of the camera.
  float viewDepth(const Vec3& p) const { return glm::dot(p - eye, forward); }
};

FrameCamera makeFrameCamera(const Camera& camera, int width, int height);

struct Bounds {
  Vec3 lo{kInfinity}, hi{-kInfinity};
  bool empty() const { return !(lo.x <= hi.x); }
};

// World-space bounding box of every instanced vertex.
Bounds sceneBounds(const Scene& scene);

// docs/scene-conventions.md's framing when the file has no camera: yfov 45 degrees, looking
// down -Z from centre + (0, 0, r / sin(22.5 deg)).
Camera defaultCamera(const Bounds& bounds);

// The image size from what the caller gave: both, one (the other follows the
// camera's aspect ratio, 16:9 without one) or neither (1920x1080).
struct ImageSize {
  int width, height;
};
Expected<ImageSize> resolveImageSize(std::optional<int> width, std::optional<int> height,
                                     const Camera* camera);

}  // namespace tessera

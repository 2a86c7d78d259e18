#include <tessera/frame_camera.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace tessera {
namespace {

// Reversed-Z projections, column-major as GLM stores them.
Mat4 reversedPerspective(float yfov, float aspect, float znear, float zfar) {
  const float f = 1.0f / std::tan(yfov * 0.5f);
  Mat4 m(0.0f);
  m[0][0] = f / aspect;
  m[1][1] = f;
  m[2][3] = -1.0f;  // w = -z_view
  if (std::isinf(zfar)) {
    m[3][2] = znear;  // z = near: z/w = near / -z_view, 1 at the near plane, 0 at infinity
  } else {
    // z = (n f + n z_view) / (f - n): w at the near plane, 0 at the far plane.
    m[2][2] = znear / (zfar - znear);
    m[3][2] = znear * zfar / (zfar - znear);
  }
  return m;
}

Mat4 reversedOrthographic(float xmag, float ymag, float znear, float zfar) {
  Mat4 m(1.0f);
  m[0][0] = 1.0f / xmag;
  m[1][1] = 1.0f / ymag;
  // z = (z_view + f) / (f - n): 1 at the near plane, 0 at the far plane.
  m[2][2] = 1.0f / (zfar - znear);
  m[3][2] = zfar / (zfar - znear);
  return m;
}

}  // namespace

FrameCamera makeFrameCamera(const Camera& camera, int width, int height) {
  FrameCamera fc;
  fc.camera = camera;
  fc.width = width;
  fc.height = height;
  fc.eye = camera.eye();
  fc.forward = camera.forward();
  fc.up = camera.up();
  fc.right = camera.right();
  // Rebuild an orthonormal view from the node matrix so a scaled camera node
  // does not skew the view.
  fc.world_to_view = glm::inverse(Mat4(Vec4(fc.right, 0.0f), Vec4(fc.up, 0.0f),
                                       Vec4(-fc.forward, 0.0f), Vec4(fc.eye, 1.0f)));
  const float aspect = float(width) / float(height);
  if (camera.projection == ProjectionType::Perspective) {
    fc.view_to_clip = reversedPerspective(camera.yfov, aspect, camera.znear, camera.zfar);
    fc.half_height = std::tan(double(camera.yfov) * 0.5);
  } else {
    // ymag is kept; the horizontal extent follows the image (SCENES.md).
    const float xmag = camera.ymag * aspect;
    fc.view_to_clip = reversedOrthographic(xmag, camera.ymag, camera.znear, camera.zfar);
    fc.half_height = camera.ymag;
  }
  fc.half_width = fc.half_height * double(aspect);
  fc.world_to_clip = fc.view_to_clip * fc.world_to_view;
  return fc;
}

Ray FrameCamera::primaryRay(double sx, double sy) const {
  const double ndc_x = 2.0 * sx / width - 1.0;
  const double ndc_y = 1.0 - 2.0 * sy / height;  // row 0 is the top
  const DVec3 r(right), u(up), f(forward);
  const double a = ndc_x * half_width, b = ndc_y * half_height;
  if (camera.projection == ProjectionType::Perspective) {
    return Ray{DVec3(eye), glm::normalize(f + a * r + b * u)};
  }
  return Ray{DVec3(eye) + a * r + b * u, f};
}

Bounds sceneBounds(const Scene& scene) {
  Bounds b;
  for (const MeshInstance& inst : scene.instances) {
    for (const Vec3& p : scene.meshes[inst.mesh].positions) {
      const Vec3 w = Vec3(inst.object_to_world * Vec4(p, 1.0f));
      b.lo = glm::min(b.lo, w);
      b.hi = glm::max(b.hi, w);
    }
  }
  return b;
}

Camera defaultCamera(const Bounds& bounds) {
  Vec3 centre(0.0f);
  float r = 1.0f;  // an empty scene still gets a valid camera
  if (!bounds.empty()) {
    centre = 0.5f * (bounds.lo + bounds.hi);
    r = std::max(0.5f * glm::length(bounds.hi - bounds.lo), 1e-6f);
  }
  const float half_fov = 22.5f * kPi / 180.0f;
  const float dist = r / std::sin(half_fov);
  Camera c;
  c.name = "default";
  c.projection = ProjectionType::Perspective;
  c.yfov = 2.0f * half_fov;
  c.znear = std::max((dist - r) / 2.0f, dist * 1e-4f);
  c.zfar = 1.5f * (dist + r);
  c.camera_to_world = Mat4(1.0f);
  c.camera_to_world[3] = Vec4(centre + Vec3(0.0f, 0.0f, dist), 1.0f);
  return c;
}

Expected<ImageSize> resolveImageSize(std::optional<int> width, std::optional<int> height,
                                     const Camera* camera) {
  // Pixel coordinates must fit the rasterizer's fixed-point guard band
  // (gbuffer/limits.h): 16384 pixels a side.
  constexpr int kMaxSide = 16384;
  auto check = [](const char* what, int v) -> Status {
    if (v <= 0 || v > kMaxSide) {
      return makeError(ErrorKind::Usage, std::string(what) + " must be between 1 and " +
                                             std::to_string(kMaxSide) + ", got " +
                                             std::to_string(v));
    }
    return {};
  };
  double aspect = 16.0 / 9.0;
  if (camera && camera->projection == ProjectionType::Perspective && camera->aspect_ratio)
    aspect = *camera->aspect_ratio;
  if (camera && camera->projection == ProjectionType::Orthographic && camera->ymag > 0)
    aspect = camera->xmag / camera->ymag;
  ImageSize size{1920, 1080};
  if (width && height) {
    size = {*width, *height};
  } else if (width) {
    if (Status s = check("width", *width); !s) return s.error();
    size = {*width, std::max(1, int(std::lround(*width / aspect)))};
  } else if (height) {
    if (Status s = check("height", *height); !s) return s.error();
    size = {std::max(1, int(std::lround(*height * aspect))), *height};
  }
  if (Status s = check("width", size.width); !s) return s.error();
  if (Status s = check("height", size.height); !s) return s.error();
  return size;
}

}  // namespace tessera

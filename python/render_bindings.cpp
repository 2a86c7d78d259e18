// tessera.Renderer, tessera.Frame (its planes as NumPy arrays) and the
// output functions write_exr and write_png.
//
// Memory. A Frame holds a shared pointer to the tessera::Frame the renderer
// drew into. Every single-channel array is a view of one of its planes, with
// the Python Frame as its base: the array keeps the frame alive, and a
// renderer never draws into a frame that Python still holds (it keeps a pool
// of two frames and reuses one only when nothing else refers to it).
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>
#include <new>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>


#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/parallel_for.h>

#include <tessera/animation.h>
#include <tessera/gltf.h>
#include <tessera/output.h>
#include <tessera/renderer.h>
#include <tessera/stats.h>

#include "common.h"

namespace tpy {
namespace {

using tessera::Aov;
using tessera::ShadingVariant;

// ---- names ----

std::string aovName(Aov a) {
  switch (a) {
    case Aov::Depth: return "depth";
    case Aov::Normal: return "normal";
    case Aov::Position: return "position";
    case Aov::Albedo: return "albedo";
    case Aov::LightCount: return "lightcount";
  }
  return "?";
}

Aov parseAovName(const std::string& name) {
  // "depth" is this module's name for the CLI's "z".
  std::optional<Aov> a = tessera::parseAov(name == "depth" ? "z" : name);
  if (!a)
    usage("unknown AOV '" + name + "' (expected depth, normal, position, albedo or lightcount)");
  return *a;
}

ShadingVariant parseVariantName(const std::string& name) {
  std::optional<ShadingVariant> v = tessera::parseVariant(name);
  if (!v) usage("unknown shading variant '" + name + "' (expected phong, gouraud, flat or toon)");
  return *v;
}

// A str, or a sequence of str.
std::vector<std::string> names(const py::object& value, const char* what) {
  std::vector<std::string> out;
  if (py::isinstance<py::str>(value)) {
    out.push_back(value.cast<std::string>());
    return out;
  }
  try {
    for (const py::handle item : value) out.push_back(item.cast<std::string>());
  } catch (const py::error_already_set&) {
    usage(std::string(what) + " expects a name or a sequence of names");
  } catch (const py::cast_error&) {
    usage(std::string(what) + " expects a name or a sequence of names");
  }
  return out;
}

// ---- the frame ----

// The G-buffer's coefficients as planes: its own per-pixel planes, or the
// material table expanded per pixel (once per frame, on first use).
struct CoefficientPlanes {
  const tessera::Plane3 *ka, *kd, *ks, *ke;
  const tessera::Plane<float>* shininess;
};
struct ExpandedCoefficients {  // kd apart (FrameHolder::diffusePlane)
  tessera::Plane3 ka, ks, ke;
  tessera::Plane<float> shininess;
};

struct FrameHolder {
  std::shared_ptr<tessera::Frame> frame;
  // See coefficientPlanes and diffusePlane; set only with the GIL held.
  std::shared_ptr<ExpandedCoefficients> expanded;
  std::shared_ptr<tessera::Plane3> expanded_kd;
  std::vector<Aov> aovs;  // asked for at render time: write_exr's default
  std::string scene_path;
  std::string settings_text;  // the EXR header's tessera/settings, as the CLI writes it
  double load_ms = 0.0, render_ms = 0.0;
  py::dict cache;  // interleaved arrays, the G-buffer dict, the stats

  int width() const { return frame->gbuffer.width; }
  int height() const { return frame->gbuffer.height; }
  const tessera::RgbaImage& image(const std::optional<std::string>& variant) const {
    if (!variant) return frame->images.front().image;
    const ShadingVariant v = parseVariantName(*variant);
    const tessera::RgbaImage* img = frame->image(v);
    if (!img) {
      std::string have;
      for (const tessera::VariantImage& vi : frame->images)
        have += (have.empty() ? "" : ", ") + std::string(tessera::variantName(vi.variant));
      usage("the frame has no variant '" + *variant + "' (rendered: " + have + ")");
    }
    return *img;
  }
  bool hasLightCount() const {
    return frame->light_count.size() == frame->gbuffer.pixelCount() && frame->gbuffer.pixelCount() > 0;
  }
  // The planes stay as long as this holder (the Python Frame) does. Called
  // with the GIL held: the planes are expanded without it (another thread
  // may do the same meanwhile), and the first result stored is kept, so a
  // view handed out never loses its memory.
  CoefficientPlanes coefficientPlanes() {
    const tessera::GBuffer& g = frame->gbuffer;
    if (g.hasPerPixelCoefficients()) return {&g.ka, &g.kd, &g.ks, &g.ke, &g.shininess};
    const tessera::Plane3* kd = &diffusePlane();
    if (!expanded) {
      auto e = std::make_shared<ExpandedCoefficients>();
      {
        py::gil_scoped_release unlocked;
        e->ka = g.ambientPlane();
        e->ks = g.specularPlane();
        e->ke = g.emissionPlane();
        e->shininess = g.shininessPlane();
      }
      if (!expanded) expanded = std::move(e);
    }
    return {&expanded->ka, kd, &expanded->ks, &expanded->ke, &expanded->shininess};
  }
  // kd alone (the albedo AOV and channels, without the other 10 planes),
  // expanded as above; coefficientPlanes' kd is this one.
  const tessera::Plane3& diffusePlane() {
    const tessera::GBuffer& g = frame->gbuffer;
    if (g.hasPerPixelCoefficients()) return g.kd;
    if (!expanded_kd) {
      auto kd = std::make_shared<tessera::Plane3>();
      {
        py::gil_scoped_release unlocked;
        *kd = g.diffusePlane();
      }
      if (!expanded_kd) expanded_kd = std::move(kd);
    }
    return *expanded_kd;
  }
};

// A read-only H x W view of one plane, based on the Python Frame `owner`.
template <class T>
py::array planeView(const py::object& owner, const T* data, int height, int width) {
  py::array a(py::dtype::of<T>(), {py::ssize_t(height), py::ssize_t(width)},
              {py::ssize_t(width) * py::ssize_t(sizeof(T)), py::ssize_t(sizeof(T))}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// H x W x C float32, the planes interleaved (one copy, in parallel, GIL
// released), read-only like the views; the array owns its memory.
py::array interleave(const std::vector<const float*>& planes, int height, int width) {
  const size_t c = planes.size();
  // A Plane's memory: the library's large-buffer allocator (huge pages, first
  // touched in parallel; <tessera/plane.h>), which on the virtual machines we
  // measure on faults 33 MB in far less time than the copy itself.
  auto* storage = new tessera::Plane<float>();
  py::capsule owner(storage, [](void* p) { delete static_cast<tessera::Plane<float>*>(p); });
  float* dst = nullptr;
  {
    py::gil_scoped_release release;
    storage->resizeUninitialized(std::max<size_t>(size_t(height) * size_t(width) * c, 1));
    dst = storage->data();
    tbb::parallel_for(0, height, [&](int y) {
      const size_t row = size_t(y) * size_t(width);
      float* d = dst + row * c;
      for (size_t k = 0; k < c; ++k) {
        const float* src = planes[k] + row;
        for (int x = 0; x < width; ++x) d[size_t(x) * c + k] = src[x];
      }
    });
  }
  py::array out(py::dtype::of<float>(), {py::ssize_t(height), py::ssize_t(width), py::ssize_t(c)},
                {py::ssize_t(width * c * sizeof(float)), py::ssize_t(c * sizeof(float)),
                 py::ssize_t(sizeof(float))},
                dst, owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

py::object cached(FrameHolder& f, const std::string& key, const std::function<py::object()>& make) {
  if (f.cache.contains(key)) return f.cache[py::str(key)];
  py::object value = make();
  f.cache[py::str(key)] = value;
  return value;
}

// The EXR channel names writeFrameExr uses (<tessera/output.h>), as planes.
struct Channel {
  const char* name;
  const float* data;
};
// `albedo` null: no albedo channels' data (their names only).
std::vector<Channel> channels(const FrameHolder& f, const tessera::RgbaImage& img,
                              const tessera::Plane3* albedo) {
  const tessera::GBuffer& g = f.frame->gbuffer;
  const auto at = [](const tessera::Plane3* p, int k) -> const float* {
    return p ? (k == 0 ? p->x : k == 1 ? p->y : p->z).data() : nullptr;
  };
  std::vector<Channel> c = {{"R", img.r.data()}, {"G", img.g.data()}, {"B", img.b.data()},
                            {"A", img.a.data()}, {"Z", g.view_depth.data()},
                            {"N.X", g.normal.x.data()}, {"N.Y", g.normal.y.data()},
                            {"N.Z", g.normal.z.data()}, {"P.X", g.position.x.data()},
                            {"P.Y", g.position.y.data()}, {"P.Z", g.position.z.data()},
                            {"albedo.R", at(albedo, 0)}, {"albedo.G", at(albedo, 1)},
                            {"albedo.B", at(albedo, 2)}};
  if (f.hasLightCount()) c.push_back({"lightcount.Y", f.frame->light_count.data()});
  return c;
}

py::array aovArray(const py::object& self, const std::string& name) {
  FrameHolder& f = self.cast<FrameHolder&>();
  const tessera::GBuffer& g = f.frame->gbuffer;
  const Aov aov = parseAovName(name);
  const int h = f.height(), w = f.width();
  switch (aov) {
    case Aov::Depth:
      return planeView(self, g.view_depth.data(), h, w);
    case Aov::LightCount:
      if (!f.hasLightCount())
        usage("the lightcount AOV needs the light counts: render with aovs=(\"lightcount\",)");
      return planeView(self, f.frame->light_count.data(), h, w);
    case Aov::Normal:
      return cached(f, "aov:normal", [&] {
        return interleave({g.normal.x.data(), g.normal.y.data(), g.normal.z.data()}, h, w);
      });
    case Aov::Position:
      return cached(f, "aov:position", [&] {
        return interleave({g.position.x.data(), g.position.y.data(), g.position.z.data()}, h, w);
      });
    case Aov::Albedo:
      return cached(f, "aov:albedo", [&] {
        const tessera::Plane3& kd = f.diffusePlane();
        return interleave({kd.x.data(), kd.y.data(), kd.z.data()}, h, w);
      });
  }
  usage("unknown AOV '" + name + "'");
}

py::array variantArray(const py::object& self, const std::optional<std::string>& variant) {
  FrameHolder& f = self.cast<FrameHolder&>();
  const tessera::RgbaImage& img = f.image(variant);
  const std::string key =
      "variant:" + std::string(tessera::variantName(variant ? parseVariantName(*variant)
                                                            : f.frame->images.front().variant));
  return cached(f, key, [&] {
    return interleave({img.r.data(), img.g.data(), img.b.data(), img.a.data()}, f.height(), f.width());
  });
}

// Made anew each time, never cached on the frame: the views' base is the
// Frame, so a cached dict would be a reference cycle (Frame -> dict -> view
// -> Frame) that keeps every frame alive.
py::dict gbufferDict(const py::object& self) {
  FrameHolder& f = self.cast<FrameHolder&>();
  {
    const tessera::GBuffer& g = f.frame->gbuffer;
    const int h = f.height(), w = f.width();
    py::dict out;
    out["depth"] = planeView(self, g.depth.data(), h, w);
    out["visibility"] = planeView(self, g.visibility.data(), h, w);
    out["view_depth"] = planeView(self, g.view_depth.data(), h, w);
    auto add3 = [&](const char* name, const tessera::Plane3& p, const char* const sfx[3]) {
      const tessera::Plane<float>* planes[3] = {&p.x, &p.y, &p.z};
      for (int k = 0; k < 3; ++k)
        out[py::str(std::string(name) + "." + sfx[k])] = planeView(self, planes[k]->data(), h, w);
    };
    static const char* const xyz[3] = {"x", "y", "z"};
    static const char* const rgb[3] = {"r", "g", "b"};
    add3("position", g.position, xyz);
    add3("normal", g.normal, xyz);
    out["material"] = planeView(self, g.material.data(), h, w);
    const CoefficientPlanes c = f.coefficientPlanes();
    add3("ka", *c.ka, rgb);
    add3("kd", *c.kd, rgb);
    add3("ks", *c.ks, rgb);
    add3("ke", *c.ke, rgb);
    out["shininess"] = planeView(self, c.shininess->data(), h, w);
    if (g.gouraud.x.size() == g.pixelCount() && g.pixelCount() > 0) add3("gouraud", g.gouraud, rgb);
    return out;
  }
}

// ---- the renderer ----

struct PyRenderer {
  explicit PyRenderer(int threads) : renderer(threads) {}
  tessera::Renderer renderer;
  std::mutex mutex;  // one render at a time
  tessera::CancelFlag cancel{false};
  // Frames to draw into: one that nothing else holds is reused, so a loop of
  // `frame = renderer.render(...)` alternates between two sets of buffers.
  static constexpr size_t kPoolSize = 2;
  std::vector<std::shared_ptr<tessera::Frame>> pool;

  std::shared_ptr<tessera::Frame> takeFrame() {
    for (const auto& f : pool) {
      if (f.use_count() == 1) return f;
    }
    auto f = std::make_shared<tessera::Frame>();
    if (pool.size() < kPoolSize) pool.push_back(f);
    return f;
  }
};

int positive(const py::object& v, const char* what) {
  long long n = 0;
  try {
    n = v.cast<long long>();
  } catch (const py::cast_error&) {
    usage(std::string(what) + " expects an integer");
  }
  if (n <= 0 || n > (1LL << 30)) usage(std::string(what) + " must be positive, got " + std::to_string(n));
  return int(n);
}

struct ScopedRender {  // a render in flight on the scene, with the GIL held at both ends
  SceneHolder& h;
  explicit ScopedRender(SceneHolder& holder) : h(holder) { ++h.renders_in_flight; }
  ~ScopedRender() { --h.renders_in_flight; }
};

std::shared_ptr<FrameHolder> render(const py::object& renderer_obj, const SceneRef& scene, const py::object& width,
                  const py::object& height, const py::object& camera, double time,
                  const py::object& variants, const std::string& specular,
                  const std::string& culling, const py::object& aovs, const py::object& animation,
                  const py::object& threads,
                  int tile_size, int lighting_tile, const std::string& ambient,
                  double blinn_scale, int toon_bands, int outline_width, double outline_depth,
                  double outline_normal, bool default_lights, const py::object& memory_budget_mb,
                  const py::object& region,
                  const py::object& fov, const py::object& look_from, const py::object& look_at) {
  PyRenderer& r = renderer_obj.cast<PyRenderer&>();
  if (!std::isfinite(time)) usage("time must be a finite number of seconds");
  tessera::RenderSettings s;
  s.time = time;
  if (!animation.is_none()) {
    if (py::isinstance<py::int_>(animation)) {
      const long long i = animation.cast<long long>();
      if (i < 0 || i > 0xFFFFFFFFLL) usage("animation index must be >= 0");
      s.animation = tessera::AnimationSelection::byIndex(uint32_t(i));
    } else if (py::isinstance<py::str>(animation)) {
      tessera::Expected<tessera::AnimationSelection> a =
          tessera::parseAnimationSelection(animation.cast<std::string>());
      if (!a) raise(a.error());
      s.animation = *a;
    } else {
      usage("animation expects None, \"all\", an animation index or a name");
    }
    // A name or index that matches none is an error even for a scene the
    // renderer would not pose (one without animations).
    tessera::Expected<std::vector<uint32_t>> chosen = tessera::selectAnimations(scene->scene, s.animation);
    if (!chosen)
      raise(tessera::makeError(chosen.error().kind,
                               (scene->path.empty() ? std::string() : scene->path + ": ") +
                                   chosen.error().message));
  }
  if (!width.is_none()) s.width = positive(width, "width");
  if (!height.is_none()) s.height = positive(height, "height");
  if (!threads.is_none()) s.threads = positive(threads, "threads");
  s.tile_size = tile_size;
  s.lighting_tile = lighting_tile;
  s.variants.clear();
  for (const std::string& name : names(variants, "variants")) {
    const ShadingVariant v = parseVariantName(name);
    if (std::find(s.variants.begin(), s.variants.end(), v) != s.variants.end())
      usage("shading variant '" + name + "' given twice");
    s.variants.push_back(v);
  }
  if (s.variants.empty()) usage("variants is empty: name at least one of phong, gouraud, flat, toon");
  if (specular == "phong") {
    s.shading.specular = tessera::SpecularModel::Phong;
  } else if (specular == "blinn") {
    s.shading.specular = tessera::SpecularModel::BlinnPhong;
  } else {
    usage("unknown specular model '" + specular + "' (expected phong or blinn)");
  }
  std::optional<tessera::CullingMode> mode = tessera::parseCulling(culling);
  if (!mode) usage("unknown culling mode '" + culling + "' (expected none, tiles or clusters)");
  s.culling = *mode;
  if (ambient == "seed") {
    s.shading.ambient = tessera::AmbientMode::Seed;
  } else if (ambient == "gl") {
    s.shading.ambient = tessera::AmbientMode::OpenGL;
  } else {
    usage("unknown ambient mode '" + ambient + "' (expected seed or gl)");
  }
  s.shading.blinn_scale = finiteFloat(py::float_(blinn_scale), "blinn_scale");
  s.shading.toon.bands = toon_bands;
  s.shading.toon.outline_width = outline_width;
  s.shading.toon.depth_threshold = finiteFloat(py::float_(outline_depth), "outline_depth");
  s.shading.toon.normal_threshold = finiteFloat(py::float_(outline_normal), "outline_normal");
  s.default_lights = default_lights;
  s.memory_budget = budgetBytes(memory_budget_mb, "memory_budget_mb");
  if (!region.is_none()) {
    std::vector<int> bounds;
    try {
      bounds = region.cast<std::vector<int>>();
    } catch (const py::cast_error&) {
    }
    if (bounds.size() != 4)
      usage("region expects (x0, y0, x1, y1): 4 integers, half-open pixel bounds");
    s.region = tessera::PixelRect{bounds[0], bounds[1], bounds[2], bounds[3]};
  }
  if (!fov.is_none()) s.fov = finiteFloat(fov, "fov");
  if (!look_from.is_none()) s.look_from = toVec3(look_from, "look_from");
  if (!look_at.is_none()) s.look_at = toVec3(look_at, "look_at");

  std::vector<Aov> aov_list;
  for (const std::string& name : names(aovs, "aovs")) {
    const Aov a = parseAovName(name);
    if (std::find(aov_list.begin(), aov_list.end(), a) != aov_list.end())
      usage("AOV '" + name + "' given twice");
    aov_list.push_back(a);
    s.light_count = s.light_count || a == Aov::LightCount;
  }

  // The camera: the scene's (None), the default framing ("default"), the
  // file's camera of that index or name, or a tessera.Camera.
  std::optional<tessera::Camera> override_camera;
  if (!camera.is_none()) {
    if (std::optional<tessera::Camera> c = cameraValue(camera)) {
      override_camera = *c;
    } else if (py::isinstance<py::str>(camera) && camera.cast<std::string>() == "default") {
      s.default_camera = true;
    } else if (py::isinstance<py::str>(camera) || py::isinstance<py::int_>(camera)) {
      tessera::Expected<tessera::Camera> chosen =
          tessera::selectCamera(scene->scene, py::str(camera).cast<std::string>());
      if (!chosen)
        raise(tessera::makeError(chosen.error().kind,
                                 (scene->path.empty() ? std::string() : scene->path + ": ") +
                                     chosen.error().message));
      override_camera = *chosen;
    } else {
      usage("camera expects None, \"default\", a camera index or name, or a tessera.Camera");
    }
  }

  std::shared_ptr<tessera::Frame> target;
  tessera::Status status;
  double render_ms = 0.0;
  std::string internal_error;
  {
    ScopedRender in_flight(*scene);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(r.mutex);
    target = r.takeFrame();
    r.cancel.store(false);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      tessera::Scene& sc = scene->scene;
      if (override_camera) {
        // No edit can run (renders_in_flight), and no other render of this
        // scene sees the swap (the mutex is held alone).
        std::unique_lock<std::shared_mutex> scene_lock(scene->camera_mutex);
        struct Swap {  // the scene's own camera back in place, whatever happens
          std::optional<tessera::Camera>& a;
          std::optional<tessera::Camera>& b;
          Swap(std::optional<tessera::Camera>& x, std::optional<tessera::Camera>& y) : a(x), b(y) { std::swap(a, b); }
          ~Swap() { std::swap(a, b); }
        } swap(sc.camera, override_camera);
        status = r.renderer.render(sc, s, *target, {nullptr, &r.cancel});
      } else {
        std::shared_lock<std::shared_mutex> scene_lock(scene->camera_mutex);
        status = r.renderer.render(sc, s, *target, {nullptr, &r.cancel});
      }
    } catch (const std::bad_alloc&) {
      status = tessera::makeError(tessera::ErrorKind::Resource, "out of memory");
    } catch (const std::exception& e) {
      internal_error = e.what();
    }
    render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  const std::string prefix = scene->path.empty() ? std::string() : scene->path + ": ";
  if (!internal_error.empty())
    throw std::runtime_error(prefix + "internal error: " + internal_error);
  if (!status) {
    const tessera::Error& e = status.error();
    std::string hint;
    if (e.kind == tessera::ErrorKind::Resource && e.message.find("memory budget") != std::string::npos)
      hint = " (set it with memory_budget_mb=)";
    raise(tessera::makeError(e.kind, prefix + e.message + hint));
  }
  auto f = std::make_shared<FrameHolder>();
  f->frame = std::move(target);
  f->aovs = std::move(aov_list);
  f->scene_path = scene->path;
  f->settings_text = tessera::renderSettingsText(s, f->frame->camera.width, f->frame->camera.height);
  f->load_ms = scene->load_ms;
  f->render_ms = render_ms;
  return f;
}

}  // namespace

void bindRender(py::module_& m) {
  m.attr("NO_PRIMITIVE") = tessera::kNoPrimitive;
  m.attr("NO_MATERIAL") = tessera::kNoMaterial;
  m.attr("BACK_FACE_BIT") = tessera::kBackFaceBit;
  m.attr("PRIMITIVE_MASK") = tessera::kPrimitiveMask;
  m.attr("VARIANTS") = py::make_tuple("phong", "gouraud", "flat", "toon");
  m.attr("AOVS") = py::make_tuple("depth", "normal", "position", "albedo", "lightcount");

  py::class_<FrameHolder, std::shared_ptr<FrameHolder>> frame(
      m, "Frame",
      "One rendered frame: the G-buffer, one image per shading variant, the light\n"
      "counts when asked for, stats and warnings.\n"
      "\n"
      "Views, no copy (read-only, their .base is this Frame, which they keep alive):\n"
      "    frame.channel(\"R\"), ... every EXR channel name: R G B A Z N.X N.Y N.Z\n"
      "        P.X P.Y P.Z albedo.R albedo.G albedo.B lightcount.Y (H x W float32)\n"
      "    frame.gbuffer          dict of every G-buffer plane (H x W each)\n"
      "    frame.aov(\"depth\"), frame.aov(\"lightcount\")   H x W\n"
      "Interleaved once, on first access, then cached on the frame (Tessera stores\n"
      "every image planar, one array per channel, so an H x W x C array cannot be a\n"
      "view of it):\n"
      "    frame.beauty, frame.variant(name)                 H x W x 4 (RGBA)\n"
      "    frame.aov(\"normal\" | \"position\" | \"albedo\")     H x W x 3\n"
      "Rows run top to bottom. Values are bit for bit those the CLI writes to its EXR.");
  frame.def_property_readonly(
      "width", [](const FrameHolder& f) { return f.width(); }, "Image width in pixels.");
  frame.def_property_readonly(
      "height", [](const FrameHolder& f) { return f.height(); }, "Image height in pixels.");
  frame.def_property_readonly(
      "variants",
      [](const FrameHolder& f) {
        py::list out;
        for (const tessera::VariantImage& vi : f.frame->images)
          out.append(std::string(tessera::variantName(vi.variant)));
        return py::tuple(out);
      },
      "The shading variants rendered, in the order asked for (beauty is the first).");
  frame.def_property_readonly(
      "aovs",
      [](const FrameHolder& f) {
        py::list out;
        for (Aov a : f.aovs) out.append(aovName(a));
        return py::tuple(out);
      },
      "The AOVs asked for at render time: write_exr writes these by default.");
  frame.def_property_readonly(
      "beauty", [](const py::object& self) { return variantArray(self, std::nullopt); },
      "The first variant's image, H x W x 4 float32 linear RGBA (A = 1 where geometry\n"
      "covers the pixel). Interleaved from the planar image once, on first access\n"
      "(about a 33 MB copy at 1080p), then cached: read-only, based on this Frame.\n"
      "frame.channel(\"R\") etc. are the planes themselves, without a copy.");
  frame.def(
      "variant", [](const py::object& self, const std::string& name) {
        return variantArray(self, name);
      },
      py::arg("name"),
      "The image of variant `name` (phong, gouraud, flat, toon), H x W x 4 float32\n"
      "RGBA, interleaved once and cached as beauty is. UsageError if not rendered.");
  frame.def(
      "aov", &aovArray, py::arg("name"),
      "An AOV as the EXR holds it:\n"
      "    'depth'      H x W float32 view: -z_view (positive), +inf on background (EXR Z)\n"
      "    'lightcount' H x W float32 view: lights evaluated per pixel (render with\n"
      "                 aovs=('lightcount',), else UsageError)\n"
      "    'normal'     H x W x 3 world-space shading normal  (N.X N.Y N.Z)\n"
      "    'position'   H x W x 3 world-space position       (P.X P.Y P.Z)\n"
      "    'albedo'     H x W x 3 kd                         (albedo.R/G/B)\n"
      "The H x W x 3 ones are interleaved once and cached; their planes are views\n"
      "in frame.gbuffer and frame.channel.");
  frame.def(
      "channel",
      [](const py::object& self, const std::string& name, const std::optional<std::string>& variant) {
        FrameHolder& f = self.cast<FrameHolder&>();
        const tessera::RgbaImage& img = f.image(variant);
        std::string known;
        const bool albedo = name.rfind("albedo.", 0) == 0;
        for (const Channel& ch : channels(f, img, albedo ? &f.diffusePlane() : nullptr)) {
          if (name == ch.name) return planeView(self, ch.data, f.height(), f.width());
          known += (known.empty() ? "" : ", ") + std::string(ch.name);
        }
        usage("the frame has no channel '" + name + "' (it has " + known + ")");
      },
      py::arg("name"), py::arg("variant") = py::none(),
      "One EXR channel as an H x W float32 view, no copy: R, G, B, A (of `variant`,\n"
      "default the first), Z, N.X, N.Y, N.Z, P.X, P.Y, P.Z, albedo.R, albedo.G,\n"
      "albedo.B, and lightcount.Y when rendered with aovs=('lightcount',).");
  frame.def_property_readonly(
      "channels",
      [](const FrameHolder& f) {
        std::vector<std::string> out;
        for (const Channel& c : channels(f, f.frame->images.front().image, nullptr))
          out.emplace_back(c.name);
        return out;
      },
      "The names frame.channel accepts.");
  frame.def_property_readonly(
      "gbuffer", &gbufferDict,
      "Every G-buffer plane (<tessera/gbuffer.h>) as an H x W view, no copy:\n"
      "    depth        float32  reversed-Z depth in [0, 1] (1 = near), -1 where empty\n"
      "    visibility   uint32   primitive id | BACK_FACE_BIT; NO_PRIMITIVE where empty\n"
      "    view_depth   float32  -z_view, +inf where empty (the depth AOV)\n"
      "    position.x/y/z, normal.x/y/z                 float32 world space\n"
      "    material     uint32   the scene's material index; NO_MATERIAL where empty\n"
      "    ka.r/g/b, kd.r/g/b, ks.r/g/b, ke.r/g/b       float32 coefficients per pixel\n"
      "    shininess    float32\n"
      "    gouraud.r/g/b  float32, only when the gouraud variant was rendered\n"
      "A new dict each time (about 30 us), of views of the same memory. A frame\n"
      "without textures or vertex colours keeps its coefficients per material; its\n"
      "ka .. shininess planes are then expanded from the materials on first use\n"
      "(once per frame, 13 float32 planes) and the views are of those.\n"
      "primitive_id() and back_face() decode visibility.");
  frame.def(
      "primitive_id",
      [](const FrameHolder& f) {
        const tessera::GBuffer& g = f.frame->gbuffer;
        py::array_t<int64_t> out({size_t(f.height()), size_t(f.width())});
        int64_t* d = out.mutable_data();
        for (size_t i = 0; i < g.pixelCount(); ++i) {
          const uint32_t v = g.visibility[i];
          d[i] = tessera::isCovered(v) ? int64_t(tessera::primitiveOf(v)) : -1;
        }
        return out;
      },
      "The primitive id per pixel, int64, -1 where nothing is drawn (a new array,\n"
      "decoded from gbuffer['visibility']).");
  frame.def(
      "back_face",
      [](const FrameHolder& f) {
        const tessera::GBuffer& g = f.frame->gbuffer;
        py::array_t<bool> out({size_t(f.height()), size_t(f.width())});
        bool* d = out.mutable_data();
        for (size_t i = 0; i < g.pixelCount(); ++i) {
          const uint32_t v = g.visibility[i];
          d[i] = tessera::isCovered(v) && tessera::isBackFace(v);
        }
        return out;
      },
      "True where a back face (of a double-sided material) was drawn (a new bool\n"
      "array, decoded from gbuffer['visibility']).");
  frame.def_property_readonly(
      "light_count",
      [](const py::object& self) -> py::object {
        FrameHolder& f = self.cast<FrameHolder&>();
        if (!f.hasLightCount()) return py::none();
        return planeView(self, f.frame->light_count.data(), f.height(), f.width());
      },
      "Lights evaluated per pixel (H x W float32 view), or None unless rendered with\n"
      "aovs=('lightcount',).");
  frame.def_property_readonly(
      "stats",
      [](FrameHolder& f) {
        return cached(f, "stats", [&] {
          tessera::StageTimings t;
          t.load = f.load_ms;
          t.total = f.load_ms + f.render_ms;
          const std::string json = tessera::statsJson(f.frame->stats, t, f.scene_path);
          return py::module_::import("json").attr("loads")(json);
        });
      },
      "The CLI's --stats JSON as a dict (scene, sizes, triangle and light counts,\n"
      "the lighting kernel, timings_ms per stage). timings_ms['load'] is the\n"
      "scene's load time, 'write' 0 (nothing was written), 'total' load + render.\n"
      "Parsed on first access, then cached (the same dict each time).");
  frame.def_property_readonly(
      "region",
      [](const FrameHolder& f) {
        const tessera::PixelRect& r = f.frame->region;
        return py::make_tuple(r.x0, r.y0, r.x1, r.y1);
      },
      "(x0, y0, x1, y1): the part rendered (render(region=)), or the whole frame.");
  frame.def_property_readonly(
      "render_ms", [](const FrameHolder& f) { return f.render_ms; },
      "Wall milliseconds of the C++ Renderer::render call (the GIL was released).");
  frame.def_property_readonly(
      "warnings", [](const FrameHolder& f) { return f.frame->warnings; },
      "This frame's warnings, one line each.");
  frame.def_property_readonly(
      "camera", [](const FrameHolder& f) { return cameraObject(f.frame->camera.camera); },
      "The camera this frame was rendered with (a free-standing copy).");
  frame.def_property_readonly(
      "world_to_view", [](const FrameHolder& f) { return fromMat4(f.frame->camera.world_to_view); },
      "4x4 float32, m[row, col]: world to view space (right-handed, looking down -Z).");
  frame.def_property_readonly(
      "view_to_clip", [](const FrameHolder& f) { return fromMat4(f.frame->camera.view_to_clip); },
      "4x4 float32: the reversed-Z projection (clip z = w at the near plane, 0 at far).");
  frame.def_property_readonly(
      "world_to_clip", [](const FrameHolder& f) { return fromMat4(f.frame->camera.world_to_clip); },
      "4x4 float32: view_to_clip @ world_to_view.");
  frame.def("__repr__", [](const FrameHolder& f) {
    // Appended piecewise: GCC 12's -Wrestrict misfires on a chain of operator+.
    std::string out = "<tessera.Frame ";
    out += std::to_string(f.width());
    out += 'x';
    out += std::to_string(f.height());
    for (size_t i = 0; i < f.frame->images.size(); ++i) {
      out += i ? ',' : ' ';
      out += tessera::variantName(f.frame->images[i].variant);
    }
    out += '>';
    return out;
  });

  py::class_<PyRenderer> renderer(
      m, "Renderer",
      "Renders frames, one at a time, reusing its buffers from frame to frame.\n"
      "\n"
      "    renderer = tessera.Renderer()              # every core; Renderer(2): two threads\n"
      "    for i in range(100):\n"
      "        frame = renderer.render(scene, width=1920, height=1080)\n"
      "\n"
      "It keeps two frames' buffers and draws into one that no Python object holds\n"
      "any more (a Frame, or an array of one), so such a loop allocates nothing\n"
      "after its second frame; a frame you keep is never drawn over.\n"
      "One render at a time per Renderer (another thread's call waits); use one\n"
      "Renderer per thread to render in parallel.");
  renderer.def(py::init([](const py::object& threads) {
                 return new PyRenderer(threads.is_none() ? 0 : positive(threads, "threads"));
               }),
               py::arg("threads") = py::none(),
               "threads: worker threads for every render (None: every core).");
  renderer.def_property_readonly(
      "threads", [](PyRenderer& r) { return r.renderer.threads(); },
      "The worker threads a render uses unless render(threads=) says otherwise.");
  renderer.def(
      "cancel", [](PyRenderer& r) { r.cancel.store(true); },
      "Stops the render in progress (call it from another thread): that render()\n"
      "raises CancelledError. The renderer looks at the request between its stages\n"
      "(geometry, G-buffer, each variant), so the stage running finishes first. A\n"
      "cancel before a render starts has no effect.");
  renderer.def(
      "render", &render, py::arg("scene"), py::arg("width") = py::none(),
      py::arg("height") = py::none(), py::arg("camera") = py::none(), py::arg("time") = 0.0,
      py::arg("variants") = py::make_tuple("phong"), py::arg("specular") = "phong",
      py::arg("culling") = "tiles", py::arg("aovs") = py::tuple(), py::kw_only(),
      py::arg("animation") = py::none(), py::arg("threads") = py::none(), py::arg("tile_size") = 64, py::arg("lighting_tile") = 16,
      py::arg("ambient") = "seed", py::arg("blinn_scale") = 4.0, py::arg("toon_bands") = 4,
      py::arg("outline_width") = 1, py::arg("outline_depth") = 0.05,
      py::arg("outline_normal") = 0.5, py::arg("default_lights") = true,
      py::arg("memory_budget_mb") = py::none(), py::arg("region") = py::none(),
      py::arg("fov") = py::none(),
      py::arg("look_from") = py::none(), py::arg("look_at") = py::none(),
      "Renders `scene` and returns a Frame. The GIL is released while it renders.\n"
      "\n"
      "width, height: pixels (None: 1920x1080, or one follows the camera's aspect).\n"
      "camera: None (the scene's camera, else the default framing), 'default' (the\n"
      "    default framing even when the scene has cameras), a glTF camera index\n"
      "    or name (as the CLI's --camera), or a tessera.Camera.\n"
      "time: seconds into the scene's animations: an animated scene is drawn posed\n"
      "    at that time (before the first key the first holds, after the last the\n"
      "    last); a scene without animations looks the same at every time.\n"
      "animation (keyword): which animations play: None or 'all', an index into\n"
      "    scene.animations, or a name (as the CLI's --animation).\n"
      "variants: names among phong, gouraud, flat, toon; one raster pass serves all.\n"
      "specular: 'phong' or 'blinn'. culling: 'none', 'tiles' or 'clusters' (the\n"
      "    same image, different speeds).\n"
      "aovs: among depth, normal, position, albedo, lightcount: what write_exr\n"
      "    writes by default; 'lightcount' also makes the renderer count lights.\n"
      "Keyword-only, as the CLI's options: threads, tile_size (8..1024),\n"
      "lighting_tile (4..32), ambient ('seed' or 'gl'), blinn_scale, toon_bands,\n"
      "outline_width, outline_depth, outline_normal, default_lights,\n"
      "memory_budget_mb, and for the default camera fov (radians), look_from,\n"
      "look_at.\n"
      "region (keyword): (x0, y0, x1, y1), half-open pixel bounds: render only that\n"
      "    part; its pixels equal a full render's bit for bit, the arrays keep the\n"
      "    full frame's size (outside it: the G-buffer's empty values, transparent\n"
      "    black, or whole raster tiles rendered as the full frame is).\n"
      "Raises UsageError, SceneError, ResourceError or CancelledError with the CLI's\n"
      "message (prefixed with the scene's path, as the CLI's is).");

  m.def(
      "write_exr",
      [](const std::filesystem::path& path, const py::object& frame_obj,
         const std::optional<std::string>& variant, const py::object& aovs) {
        if (!py::isinstance<FrameHolder>(frame_obj)) usage("write_exr expects a tessera.Frame");
        FrameHolder& f = frame_obj.cast<FrameHolder&>();
        std::vector<Aov> list = f.aovs;
        if (!aovs.is_none()) {
          list.clear();
          for (const std::string& name : names(aovs, "aovs")) list.push_back(parseAovName(name));
        }
        const tessera::RgbaImage& img = f.image(variant);
        tessera::Status s;
        {
          py::gil_scoped_release release;
          tessera::FrameExrOptions options;  // the CLI's header: camera, scene, settings
          options.exr.attributes.camera = tessera::exrCamera(f.frame->camera);
          if (!f.scene_path.empty()) options.exr.attributes.strings.emplace_back("tessera/scene", f.scene_path);
          options.exr.attributes.strings.emplace_back("tessera/settings", f.settings_text);
          s = tessera::writeFrameExr(path, img, f.frame->gbuffer, list, &f.frame->light_count,
                                     std::nullopt, options);
        }
        if (!s) {
          tessera::Error e = s.error();
          if (e.message.find("RenderSettings::light_count") != std::string::npos)
            e.message = path.string() + ": the lightcount AOV needs the light counts: render with "
                                        "aovs=(\"lightcount\",)";
          raise(e);
        }
      },
      py::arg("path"), py::arg("frame"), py::arg("variant") = py::none(),
      py::arg("aovs") = py::none(),
      "Writes the frame as `tessera render -o path` does: a ZIP-compressed float\n"
      "EXR of R, G, B, A (of `variant`, default the first) and the AOV channels of\n"
      "`aovs` (default: those the frame was rendered with). Written to a temporary\n"
      "file and renamed into place; OutputError when it cannot be written. The GIL\n"
      "is released while it writes.");

  m.def(
      "write_png",
      [](const std::filesystem::path& path, const py::object& image,
         const std::optional<std::string>& variant, const py::object& exposure,
         const std::string& tonemap, int bits) {
        tessera::DisplaySettings display;
        std::optional<tessera::Tonemap> op = tessera::parseTonemap(tonemap);
        if (!op) usage("unknown tone-mapping operator '" + tonemap + "' (expected none, neutral, reinhard or aces)");
        display.tonemap = *op;
        if (bits != 8 && bits != 16) usage("bits must be 8 or 16, got " + std::to_string(bits));
        display.bits = bits;
        const bool auto_exposure = py::isinstance<py::str>(exposure) && exposure.cast<std::string>() == "auto";
        if (!auto_exposure) display.exposure = finiteFloat(exposure, "exposure (a number of stops, or \"auto\")");

        // A Frame's image, or an RgbaImage made from the array.
        tessera::RgbaImage from_array;
        const tessera::RgbaImage* img = nullptr;
        py::object keep;  // the frame, alive while the GIL is released
        if (py::isinstance<FrameHolder>(image)) {
          keep = image;
          img = &image.cast<FrameHolder&>().image(variant);
        } else {
          if (variant) usage("write_png: variant applies to a Frame, not an array");
          py::array a;
          try {
            a = py::array::ensure(image);
          } catch (const py::error_already_set&) {
          }
          if (!a || (a.ndim() != 2 && a.ndim() != 3) ||
              (a.ndim() == 3 && a.shape(2) != 3 && a.shape(2) != 4))
            usage("write_png expects a Frame or an H x W, H x W x 3 or H x W x 4 array");
          const char kind = a.dtype().kind();
          if (kind != 'f' && kind != 'i' && kind != 'u')
            usage("write_png: the array must hold numbers, not dtype " +
                  py::str(a.dtype()).cast<std::string>());
          const py::ssize_t h = a.shape(0), w = a.shape(1);
          if (h <= 0 || w <= 0 || h > (1 << 20) || w > (1 << 20))
            usage("write_png: the image is empty or too large");
          auto f32 = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
          const size_t c = a.ndim() == 3 ? size_t(a.shape(2)) : 1;
          from_array.resizeUninitialized(int(w), int(h));
          const float* src = f32.data();
          for (size_t i = 0; i < size_t(h) * size_t(w); ++i) {
            const float* p = src + i * c;
            from_array.r[i] = p[0];
            from_array.g[i] = p[c == 1 ? 0 : 1];
            from_array.b[i] = p[c == 1 ? 0 : 2];
            from_array.a[i] = c == 4 ? p[3] : 1.0f;
          }
          img = &from_array;
        }
        tessera::Status s;
        {
          py::gil_scoped_release release;
          if (auto_exposure) display.exposure = tessera::autoExposure(*img);
          s = tessera::writeFramePng(path, *img, display);
        }
        if (!s) raise(s.error());
        return display.exposure;
      },
      py::arg("path"), py::arg("image"), py::arg("variant") = py::none(),
      py::arg("exposure") = 0.0, py::arg("tonemap") = "neutral", py::arg("bits") = 8,
      "Writes an sRGB PNG, as `tessera render --png` does:\n"
      "    stored = quantize(srgb(tonemap(linear * 2^exposure)))\n"
      "`image` is a Frame (its `variant`, default the first) or a linear H x W\n"
      "(grey), H x W x 3 or H x W x 4 array (alpha only counts for auto exposure).\n"
      "exposure: stops, or 'auto' (log-average luminance of the covered pixels to\n"
      "middle grey). tonemap: 'none' (clamp), 'neutral' (default), 'reinhard',\n"
      "'aces'. bits: 8 or 16. Returns the exposure applied. OutputError when it\n"
      "cannot be written.");
}

}  // namespace tpy

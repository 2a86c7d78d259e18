// The persistent Renderer: frame after frame into one Frame gives, bit for
// bit, what a fresh render of the same request gives, whatever changed in
// between (size, camera, scene, lights, variants, threads); the light lists
// are built once per frame for every lit variant; progress and cancellation
// reach the caller; resident memory stays flat over a loop of frames.
#include <gtest/gtest.h>

#include <sys/mman.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <tessera/gltf.h>
#include <tessera/renderer.h>

#include "frame_equality.h"
#include "random_triangles.h"
#include "sanitized.h"

namespace tessera {
namespace {

const char* kRoom = TESSERA_SOURCE_DIR "/assets/default/room.gltf";

Frame freshRender(const Scene& scene, const RenderSettings& settings) {
  Expected<Frame> frame = render(scene, settings);
  EXPECT_TRUE(frame.ok()) << frame.error().message;
  return frame.ok() ? std::move(*frame) : Frame{};
}

Scene loadRoom() {
  Expected<LoadedScene> loaded = loadGltf(kRoom);
  EXPECT_TRUE(loaded.ok()) << loaded.error().message;
  return loaded.ok() ? std::move(loaded->scene) : Scene{};
}

// A sequence of requests that changes one thing at a time, each rendered by
// one Renderer into one Frame and compared with a fresh render.
TEST(Renderer, EveryFrameOfASequenceEqualsAFreshRender) {
  Scene scene = loadRoom();
  ASSERT_FALSE(scene.meshes.empty());
  Renderer renderer(2);
  Frame frame;
  RenderSettings s;
  s.width = 160;
  s.height = 90;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Toon};
  s.light_count = true;

  struct Step {
    const char* what;
    void (*change)(Scene&, RenderSettings&);
  };
  const Step steps[] = {
      {"first frame", [](Scene&, RenderSettings&) {}},
      {"same request again", [](Scene&, RenderSettings&) {}},
      {"camera moved",
       [](Scene& sc, RenderSettings&) { sc.camera->camera_to_world[3] += Vec4(0.3f, 0.1f, 0, 0); }},
      {"larger image",
       [](Scene&, RenderSettings& st) {
         st.width = 320;
         st.height = 180;
       }},
      {"smaller image, other aspect",
       [](Scene&, RenderSettings& st) {
         st.width = 96;
         st.height = 128;
       }},
      {"instance moved",
       [](Scene& sc, RenderSettings&) {
         sc.instances[0].object_to_world[3] += Vec4(0, 0.2f, 0, 0);
       }},
      {"mesh added",
       [](Scene& sc, RenderSettings&) {
         Mesh tri;
         tri.positions = {{-1, 0.5f, 0}, {1, 0.5f, 0}, {0, 2, 0}};
         tri.normals.assign(3, Vec3(0, 0, 1));
         tri.indices = {0, 1, 2};
         sc.meshes.push_back(tri);
         sc.instances.push_back({uint32_t(sc.meshes.size() - 1), Mat4(1.0f)});
       }},
      {"lights added",
       [](Scene& sc, RenderSettings&) {
         for (int i = 0; i < 40; ++i) {
           Light l;
           l.type = LightType::Point;
           l.position = Vec3(-3.0f + 0.15f * float(i), 1.0f, -1.0f + 0.05f * float(i));
           l.diffuse = l.specular = Vec3(0.2f, 0.1f, 0.05f * float(i % 5));
           l.attenuation = Vec3(1.0f, 0.0f, 2.0f);
           l.range = 2.0f;
           sc.lights.push_back(l);
         }
       }},
      {"every variant, clusters",
       [](Scene&, RenderSettings& st) {
         st.variants = {ShadingVariant::Flat, ShadingVariant::Phong, ShadingVariant::Gouraud,
                        ShadingVariant::Toon};
         st.culling = CullingMode::Clusters;
       }},
      {"lights removed",
       [](Scene& sc, RenderSettings&) { sc.lights.resize(1); }},
      {"one thread, Blinn-Phong",
       [](Scene&, RenderSettings& st) {
         st.threads = 1;
         st.shading.specular = SpecularModel::BlinnPhong;
       }},
      {"default camera, no light counts",
       [](Scene&, RenderSettings& st) {
         st.default_camera = true;
         st.light_count = false;
         st.variants = {ShadingVariant::Phong};
       }},
  };
  for (const Step& step : steps) {
    step.change(scene, s);
    ASSERT_TRUE(renderer.render(scene, s, frame)) << step.what;
    expectSameFrame(frame, freshRender(scene, s), step.what);
  }
}

// A camera in the settings draws what the same camera in the scene draws.
TEST(Renderer, TheSettingsCameraOverridesTheScenes) {
  Scene scene = loadRoom();
  ASSERT_TRUE(scene.camera.has_value());
  Camera other = *scene.camera;
  other.camera_to_world[3] += Vec4(0.4f, -0.2f, 0.3f, 0.0f);
  other.yfov *= 0.8f;
  RenderSettings s;
  s.width = 96;
  s.height = 64;
  s.camera = other;
  const Frame overridden = freshRender(scene, s);
  s.camera.reset();
  const Frame original = freshRender(scene, s);
  scene.camera = other;
  const Frame moved = freshRender(scene, s);
  expectSameFrame(overridden, moved, "settings camera vs scene camera");
  EXPECT_FALSE(samePlane(overridden.gbuffer.depth, original.gbuffer.depth));
}

TEST(Renderer, LightListsAreBuiltOnceForEveryLitVariant) {
  const Scene scene = loadRoom();
  RenderSettings s;
  s.width = 128;
  s.height = 72;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Gouraud, ShadingVariant::Flat,
                ShadingVariant::Toon};
  const Frame all = freshRender(scene, s);
  EXPECT_EQ(all.stats.light_list_builds, 1);
  // Shared lists give each variant what it gets rendered alone.
  for (const VariantImage& vi : all.images) {
    RenderSettings alone = s;
    alone.variants = {vi.variant};
    const Frame one = freshRender(scene, alone);
    ASSERT_EQ(one.images.size(), 1u);
    const RgbaImage& a = vi.image;
    const RgbaImage& b = one.images[0].image;
    EXPECT_TRUE(samePlane(a.r, b.r) && samePlane(a.g, b.g) && samePlane(a.b, b.b) &&
                samePlane(a.a, b.a))
        << variantName(vi.variant);
  }
  RenderSettings unlit = s;
  unlit.variants = {ShadingVariant::Gouraud};
  EXPECT_EQ(freshRender(scene, unlit).stats.light_list_builds, 0);
}

// Records the stages in the order they begin and end.
class StageLog final : public ProgressListener {
 public:
  void begin(std::string_view stage, size_t) override {
    events.push_back(std::string("+").append(stage));
  }
  void advance(size_t) override {}
  void end() override { events.push_back("-"); }
  std::vector<std::string> events;
};

TEST(Renderer, ReportsEveryStageInOrder) {
  const Scene scene = loadRoom();
  RenderSettings s;
  s.width = 64;
  s.height = 36;
  s.variants = {ShadingVariant::Toon, ShadingVariant::Phong};
  StageLog log;
  Renderer renderer(1);
  Frame frame;
  ASSERT_TRUE(renderer.render(scene, s, frame, {&log, nullptr}));
  const std::vector<std::string> want = {"+geometry", "-", "+gbuffer", "-",
                                         "+toon",     "-", "+phong",   "-"};
  EXPECT_EQ(log.events, want);
}

// Sets the flag when a given stage begins, as a signal handler would.
class CancelAt final : public ProgressListener {
 public:
  CancelAt(std::string stage, CancelFlag& flag) : stage_(std::move(stage)), flag_(flag) {}
  void begin(std::string_view stage, size_t) override {
    begun.emplace_back(stage);
    if (stage == stage_) flag_.store(true);
  }
  void advance(size_t) override {}
  void end() override {}
  std::vector<std::string> begun;

 private:
  std::string stage_;
  CancelFlag& flag_;
};

TEST(Renderer, CancellationStopsAtTheNextStageAndTheRendererStaysUsable) {
  const Scene scene = loadRoom();
  RenderSettings s;
  s.width = 64;
  s.height = 36;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Toon};
  Renderer renderer(2);
  Frame frame;
  {
    CancelFlag flag{true};
    const Status st = renderer.render(scene, s, frame, {nullptr, &flag});
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().kind, ErrorKind::Cancelled);
  }
  {
    CancelFlag flag{false};
    CancelAt at("gbuffer", flag);
    const Status st = renderer.render(scene, s, frame, {&at, &flag});
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().kind, ErrorKind::Cancelled);
    // The G-buffer stage finished; no variant started.
    EXPECT_EQ(at.begun, (std::vector<std::string>{"geometry", "gbuffer"}));
  }
  {
    // Set as the only variant's pass begins: its tiles stop, and the frame
    // is not reported as rendered.
    RenderSettings one = s;
    one.variants = {ShadingVariant::Phong};
    CancelFlag flag{false};
    CancelAt at("phong", flag);
    const Status st = renderer.render(scene, one, frame, {&at, &flag});
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().kind, ErrorKind::Cancelled);
  }
  CancelFlag flag{false};
  ASSERT_TRUE(renderer.render(scene, s, frame, {nullptr, &flag}));
  expectSameFrame(frame, freshRender(scene, s), "after three cancelled frames");
}

TEST(Renderer, ErrorsComeBackAsValuesAndTheRendererStaysUsable) {
  const Scene scene = loadRoom();
  Renderer renderer(2);
  Frame frame;
  RenderSettings bad;
  bad.width = 64;
  bad.height = 36;
  bad.tile_size = 3;
  Status st = renderer.render(scene, bad, frame);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().kind, ErrorKind::Usage);

  Scene broken = scene;
  broken.instances.push_back({uint32_t(broken.meshes.size()), Mat4(1.0f)});
  RenderSettings s;
  s.width = 64;
  s.height = 36;
  st = renderer.render(broken, s, frame);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().kind, ErrorKind::Scene);

  RenderSettings tight = s;
  tight.memory_budget = 1024;  // bytes: nothing fits
  st = renderer.render(scene, tight, frame);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().kind, ErrorKind::Resource);
  EXPECT_EQ(st.error().message.find("--"), std::string::npos) << "names a CLI flag: "
                                                              << st.error().message;

  ASSERT_TRUE(renderer.render(scene, s, frame));
  expectSameFrame(frame, freshRender(scene, s), "after three failed frames");
}

// Resident set size in bytes (Linux), 0 where /proc cannot be read.
size_t residentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long pages = 0, resident = 0;
  const int n = std::fscanf(f, "%lu %lu", &pages, &resident);
  std::fclose(f);
  return n == 2 ? size_t(resident) * size_t(4096) : 0;
}

// 50 frames at 1080p through one Renderer: what the first frame made
// resident is all a steady frame needs, and the last frame is identical to
// a fresh render (the sequence test above compares every frame).
using testing::kSanitized;

TEST(Renderer, FiftyFramesAt1080pKeepResidentMemoryFlat) {
  if (residentBytes() == 0) GTEST_SKIP() << "no /proc/self/statm to read resident memory from";
  if (kSanitized) GTEST_SKIP() << "a sanitizer's allocator keeps freed memory in quarantine";
  Scene scene;
  scene.materials.push_back(phongMaterial(Vec3(0.6f), Vec3(0.3f), 16.0f, Vec3(0.6f)));
  scene.meshes.emplace_back();
  scene.meshes[0].material = 0;
  scene.instances.push_back({0, Mat4(1.0f)});
  addRandomTriangles(scene, 1000, 7);
  for (int i = 0; i < 32; ++i) {
    Light l;
    l.type = LightType::Point;
    l.position = Vec3(-3.0f + 0.1f * float(i), 2.0f * std::sin(float(i)), -4.0f);
    l.attenuation = Vec3(1.0f, 0.0f, 1.0f);
    l.range = 3.0f;
    scene.lights.push_back(l);
  }
  Camera cam;
  cam.yfov = 1.0f;
  scene.camera = cam;
  RenderSettings s;
  s.width = 1920;
  s.height = 1080;
  Renderer renderer(2);
  Frame frame;
  size_t after_first = 0, most = 0;
  for (int f = 0; f < 50; ++f) {
    // The camera turns a little every frame: new bins, new light lists.
    const float a = 0.004f * float(f);
    scene.camera->camera_to_world =
        Mat4(Vec4(std::cos(a), 0, -std::sin(a), 0), Vec4(0, 1, 0, 0),
             Vec4(std::sin(a), 0, std::cos(a), 0), Vec4(0, 0, 0, 1));
    ASSERT_TRUE(renderer.render(scene, s, frame)) << "frame " << f;
    const size_t rss = residentBytes();
    if (f == 0) after_first = rss;
    most = std::max(most, rss);
  }
  // Allow what malloc's free lists move around (a few MB of bins and light
  // lists), far below one G-buffer (182 MB) or even one image plane (8 MB).
  EXPECT_LT(most, after_first + (size_t(4) << 20))
      << "after the first frame " << (after_first >> 20) << " MiB, at most " << (most >> 20)
      << " MiB";
  expectSameFrame(frame, freshRender(scene, s), "frame 50");
}

// RenderSettings::image_takes_gbuffer_planes: the Phong image is the same,
// written over the G-buffer's depth, view-depth and position x/y planes,
// which the frame then lacks; a steady frame allocates nothing (the planes
// go back and forth), and with another variant, or after the setting is
// dropped, the frame is whole again. Drawn at a width that is not a whole
// number of vectors, and random triangles with background between them, so
// spans end in masked vectors and empty ones.
TEST(Renderer, TheImageWrittenOverTheGBufferPlanesChangesNoPixel) {
  for (const bool room : {true, false}) {
    SCOPED_TRACE(room ? "room" : "random triangles");
    Scene scene = room ? loadRoom() : randomTriangleScene(300, 7, 1.0f);
    ASSERT_FALSE(scene.meshes.empty());
    RenderSettings whole;
    whole.width = 163;
    whole.height = 91;
    RenderSettings takes = whole;
    takes.image_takes_gbuffer_planes = true;
    const Expected<Frame> want = render(scene, whole);
    ASSERT_TRUE(want) << want.error().message;

    Renderer renderer(2);
    Frame frame;
    for (int i = 0; i < 3; ++i) {
      SCOPED_TRACE(i);
      ASSERT_TRUE(renderer.render(scene, takes, frame).ok());
      EXPECT_TRUE(frame.gbuffer.depth.empty());
      EXPECT_TRUE(frame.gbuffer.view_depth.empty());
      EXPECT_TRUE(frame.gbuffer.position.x.empty());
      EXPECT_TRUE(frame.gbuffer.position.y.empty());
      ASSERT_EQ(frame.images.size(), 1u);
      const RgbaImage& got = frame.images[0].image;
      const RgbaImage& ref = want->images[0].image;
      EXPECT_TRUE(samePlane(got.r, ref.r) && samePlane(got.g, ref.g) &&
                  samePlane(got.b, ref.b) && samePlane(got.a, ref.a));
      EXPECT_TRUE(samePlane(frame.gbuffer.visibility, want->gbuffer.visibility));
      EXPECT_TRUE(samePlane(frame.gbuffer.position.z, want->gbuffer.position.z));
      EXPECT_TRUE(samePlane3(frame.gbuffer.normal, want->gbuffer.normal));
      if (i > 0) {
        EXPECT_EQ(frame.stats.alloc_bytes, 0u);  // steady
      }
    }
    // Dropped, or another variant beside Phong: the frame is whole.
    ASSERT_TRUE(renderer.render(scene, whole, frame).ok());
    expectSameFrame(frame, *want, "setting dropped");
    RenderSettings two = takes;
    two.variants = {ShadingVariant::Phong, ShadingVariant::Toon};
    const Expected<Frame> want_two = render(scene, two);
    ASSERT_TRUE(want_two) << want_two.error().message;
    ASSERT_TRUE(renderer.render(scene, takes, frame).ok());
    ASSERT_TRUE(renderer.render(scene, two, frame).ok());
    expectSameFrame(frame, *want_two, "two variants");
  }
}

// Whether any 4 KiB page of [first, first + bytes) is resident.
bool anyPageResident(const void* first, size_t bytes) {
  const size_t page = 4096;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(first) / page * page;
  const uintptr_t end = reinterpret_cast<uintptr_t>(first) + bytes;
  std::vector<unsigned char> resident((end - begin + page - 1) / page);
  if (mincore(reinterpret_cast<void*>(begin), end - begin, resident.data()) != 0) return true;
  for (const unsigned char r : resident)
    if (r & 1u) return true;
  return false;
}

// The G-buffer's contract (GBuffer::reshape): in a fresh G-buffer, pages of
// the planes whose empty value is zero that hold only empty pixels are never
// faulted in. No stage may read them either (a read faults a page in just
// as a write does): a floor ending 100 units away, below the camera, leaves
// the top ~550 rows of a 1080p frame empty, over 4 MiB of each plane, and
// the 2 MiB-aligned pages wholly inside them must stay out of memory
// through the whole frame (checked page by page of 4 KiB, so huge pages
// or not).
TEST(Renderer, BackgroundPagesOfTheZeroPlanesAreNeverFaultedIn) {
  Scene scene;
  scene.materials.push_back(phongMaterial(Vec3(0.8f), Vec3(0.2f), 8.0f));
  Mesh floor;
  floor.positions = {{-50, -1, 0}, {50, -1, 0}, {50, -1, -100}, {-50, -1, -100}};
  floor.normals.assign(4, Vec3(0, 1, 0));
  floor.indices = {0, 1, 2, 0, 2, 3};
  scene.meshes.push_back(floor);
  scene.instances.push_back({0, Mat4(1.0f)});
  scene.camera = Camera{};  // at the origin, looking down -Z: the horizon is the middle row
  for (const bool takes : {false, true}) {
    SCOPED_TRACE(takes ? "image over the G-buffer planes" : "image of its own");
    RenderSettings s;
    s.width = 1920;
    s.height = 1080;
    s.image_takes_gbuffer_planes = takes;
    Renderer renderer(2);
    Frame frame;
    ASSERT_TRUE(renderer.render(scene, s, frame).ok());
    const GBuffer& gb = frame.gbuffer;
    // The empty rows, found from the visibility plane.
    int empty_rows = 0;
    while (empty_rows < gb.height &&
           std::all_of(gb.visibility.data() + gb.index(0, empty_rows),
                       gb.visibility.data() + gb.index(0, empty_rows + 1),
                       [](uint32_t v) { return v == kNoPrimitive; }))
      ++empty_rows;
    ASSERT_LT(empty_rows, 600);
    const size_t empty_bytes = size_t(empty_rows) * size_t(gb.width) * sizeof(float);
    const size_t huge = size_t(2) << 20;
    // Over 4 MiB: a whole aligned 2 MiB page lies inside wherever the plane starts.
    ASSERT_GT(empty_bytes, 2 * huge);
    std::vector<std::pair<const char*, const float*>> planes = {
        {"normal.x", gb.normal.x.data()}, {"normal.y", gb.normal.y.data()},
        {"normal.z", gb.normal.z.data()}, {"position.z", gb.position.z.data()}};
    if (takes) {  // the image's B and A are written over them, its zeros not stored
      planes.push_back({"image.b (position.x)", frame.images[0].image.b.data()});
      planes.push_back({"image.a (position.y)", frame.images[0].image.a.data()});
    } else {
      planes.push_back({"position.x", gb.position.x.data()});
      planes.push_back({"position.y", gb.position.y.data()});
    }
    for (const auto& [name, data] : planes) {
      SCOPED_TRACE(name);
      ASSERT_NE(data, nullptr);
      const uintptr_t start = reinterpret_cast<uintptr_t>(data);
      const uintptr_t first = (start + huge - 1) / huge * huge;  // whole 2 MiB pages of empty rows
      const uintptr_t last = (start + empty_bytes) / huge * huge;
      ASSERT_LT(first, last) << "no whole 2 MiB page inside the empty rows";
      EXPECT_FALSE(anyPageResident(reinterpret_cast<const void*>(first), last - first));
      // The rows that show the floor are resident, as a check of the check.
      EXPECT_TRUE(anyPageResident(data + gb.index(0, empty_rows + 1), 4096));
    }
  }
}

}  // namespace
}  // namespace tessera

namespace tessera {
namespace {

// A region render equals the full render inside the region, bit for bit, in
// every plane and variant; outside it, tiles are rendered as in the full
// frame or empty, and empty farther than a tile from the region.
TEST(Renderer, ARegionEqualsTheFullFrameInsideItAndIsEmptyOutside) {
  const Scene scene = loadRoom();
  RenderSettings s;
  s.width = 211;
  s.height = 127;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Toon, ShadingVariant::Flat,
                ShadingVariant::Gouraud};
  s.light_count = true;
  Renderer renderer(2);
  for (int tile : {64, 24}) {
    s.tile_size = tile;
    s.region.reset();
    const Frame full = freshRender(scene, s);
    ASSERT_EQ(full.region, (PixelRect{0, 0, 211, 127}));
    // Odd corners, a tile-aligned block (its edges where outlines meet
    // cleared tiles without the margin), a single pixel, the whole frame.
    for (const PixelRect r : {PixelRect{37, 11, 150, 90}, PixelRect{64, 0, 128, 64},
                              PixelRect{105, 63, 106, 64}, PixelRect{0, 0, 211, 127}}) {
      s.region = r;
      Frame part;
      ASSERT_TRUE(renderer.render(scene, s, part));
      EXPECT_EQ(part.region, r);
      const std::string what = "tile " + std::to_string(tile) + " region " +
                               std::to_string(r.x0) + "," + std::to_string(r.y0) + "," +
                               std::to_string(r.x1) + "," + std::to_string(r.y1);
      size_t inside_covered = 0, mismatches = 0, outside_nonempty = 0;
      const GBuffer& a = part.gbuffer;
      const GBuffer& b = full.gbuffer;
      for (int y = 0; y < 127; ++y) {
        for (int x = 0; x < 211; ++x) {
          const size_t p = a.index(x, y);
          if (r.contains(x, y)) {
            inside_covered += isCovered(b.visibility[p]);
            auto same = [&](const Plane<float>& u, const Plane<float>& v) {
              return std::memcmp(&u[p], &v[p], sizeof(float)) == 0;
            };
            bool ok = a.visibility[p] == b.visibility[p] && same(a.view_depth, b.view_depth) &&
                      same(a.depth, b.depth) && same(a.normal.x, b.normal.x) &&
                      same(a.position.z, b.position.z) && a.material[p] == b.material[p] &&
                      a.coefficients(p).kd.y == b.coefficients(p).kd.y &&
                      a.coefficients(p).shininess == b.coefficients(p).shininess &&
                      same(part.light_count, full.light_count);
            for (size_t i = 0; i < part.images.size(); ++i) {
              const RgbaImage& u = part.images[i].image;
              const RgbaImage& v = full.images[i].image;
              ok = ok && same(u.r, v.r) && same(u.g, v.g) && same(u.b, v.b) && same(u.a, v.a);
            }
            mismatches += !ok;
          } else {
            // Outside: the tiles around the region are rendered as in the full
            // frame (same visibility), those farther away are empty.
            const int far = tile + 2;
            const bool far_away =
                !r.intersects(PixelRect{x - far, y - far, x + far + 1, y + far + 1});
            bool empty = !isCovered(a.visibility[p]);
            for (const VariantImage& vi : part.images) empty = empty && vi.image.a[p] == 0.0f;
            outside_nonempty += far_away ? !empty : !(empty || a.visibility[p] == b.visibility[p]);
          }
        }
      }
      EXPECT_EQ(mismatches, 0u) << what;
      EXPECT_EQ(outside_nonempty, 0u) << what;
      if (r.width() > 10) {
        EXPECT_GT(inside_covered, size_t(r.width() * r.height() / 2)) << what;
      }
    }
  }
  s.region = PixelRect{0, 0, 212, 10};  // past the right edge
  Frame bad;
  const Status st = renderer.render(scene, s, bad);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().kind, ErrorKind::Usage);
  s.region = PixelRect{5, 5, 5, 9};  // empty
  EXPECT_FALSE(renderer.render(scene, s, bad));
}

}  // namespace
}  // namespace tessera

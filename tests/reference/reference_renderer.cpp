#include "reference_renderer.h"

#include <map>
#include <stdexcept>

#include "intersect.h"
#include "screen_bins.h"

namespace reference {

const RefImage& RefFrame::image(Variant v) const {
  for (const RefImage& i : images)
    if (i.variant == v) return i;
  throw std::logic_error("variant not rendered");
}

namespace {

struct Tracer {
  const tessera::Scene& scene;
  const RefCamera& cam;
  const std::vector<RefTriangle>& tris;
  const ScreenBins& bins;

  // Both texcoord sets at weights w of triangle t, with their values one
  // pixel step away: where the rays through the neighbouring pixel centres
  // meet the triangle's plane.
  SurfaceUv footprint(const RefTriangle& t, const D3& w, double sx, double sy) const {
    D3 wx = w, wy = w;
    if (!planeWeights(cam.ray(sx + 1.0, sy), t, wx)) wx = w;
    if (!planeWeights(cam.ray(sx, sy + 1.0), t, wy)) wy = w;
    SurfaceUv uv;
    for (int s = 0; s < 2; ++s) {
      auto at = [&](const D3& b) { return b.x * t.v[0].uv[s] + b.y * t.v[1].uv[s] + b.z * t.v[2].uv[s]; };
      uv.set[s] = {at(w), at(wx), at(wy)};
    }
    return uv;
  }

  struct Result {
    int tri = -1;
    Hit hit;
    bool back = false;
    bool ambiguous = false;
  };

  Result nearest(double sx, double sy, double fx, double fy) const {
    const Ray ray = cam.ray(sx, sy);
    Result r;
    for (const int i : bins.at(sx, sy)) {
      const RefTriangle& t = tris[size_t(i)];
      Hit h;
      if (!intersect(ray, t, h) || !(h.t < r.hit.t)) continue;
      const tessera::Material& m = scene.materials[t.material];
      const bool back = glm::dot(ray.dir, glm::cross(t.v[1].p - t.v[0].p, t.v[2].p - t.v[0].p)) > 0.0;
      if (back && !m.double_sided) continue;
      const D3 p = ray.origin + h.t * ray.dir;
      const double z = cam.viewDepth(p);
      if (z < cam.znear || z > cam.zfar) continue;
      if (m.alpha_mode == tessera::AlphaMode::Mask) {
        Unsure u;
        const double a = baseAlpha(scene, t, h.w, footprint(t, h.w, fx, fy), u);
        Unsure at_cutoff;
        at_cutoff.near(a, m.alpha_cutoff, 1e-3);
        if (at_cutoff.set || u.set) r.ambiguous = true;
        if (a < m.alpha_cutoff) continue;
      }
      r.tri = i;
      r.hit = h;
      r.back = back;
    }
    return r;
  }
};

}  // namespace

RefFrame renderReference(const tessera::Scene& scene, const RefSettings& s) {
  RefFrame f;
  f.width = s.width;
  f.height = s.height;
  f.camera = makeCamera(scene, s.width, s.height, s.default_camera);
  const RefCamera& cam = f.camera;
  const std::vector<RefTriangle> tris = worldTriangles(scene);
  const LightRig rig = makeRig(scene, s.gl_ambient, s.default_lights, cam.forward, cam.up, cam.right);
  LightingOptions lo;
  lo.blinn = s.blinn;
  lo.blinn_scale = s.blinn_scale;
  lo.gl_ambient = s.gl_ambient;
  lo.toon_bands = s.toon_bands;
  LightingOptions toon = lo;
  toon.toon = true;

  const ScreenBins bins(cam, tris);
  const Tracer tracer{scene, cam, tris, bins};
  const size_t n = size_t(s.width) * size_t(s.height);
  f.px.resize(n);
  for (Variant v : s.variants) f.images.push_back({v, std::vector<D3>(n, D3(0.0)), std::vector<char>(n, 0)});
  std::map<int, VertexColours> gouraud;
  std::map<int, FlatColour> flat;
  // 1/32 px: four times the largest move of an edge when vertices snap to
  // the 1/256 px grid (1/512 px per axis), so a rasterizer's coverage can
  // only differ from the exact one inside it.
  constexpr double kEdge = 1.0 / 32.0;

  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const size_t i = size_t(y) * size_t(s.width) + size_t(x);
      const double sx = x + 0.5, sy = y + 0.5;
      const Tracer::Result r = tracer.nearest(sx, sy, sx, sy);
      RefPixel& p = f.px[i];
      p.ambiguous = r.ambiguous;
      for (const D2 o : {D2(kEdge, 0), D2(-kEdge, 0), D2(0, kEdge), D2(0, -kEdge)}) {
        const Tracer::Result q = tracer.nearest(sx + o.x, sy + o.y, sx, sy);
        if (q.tri != r.tri || q.back != r.back || q.ambiguous) p.ambiguous = true;
      }
      if (r.tri < 0) continue;
      const RefTriangle& t = tris[size_t(r.tri)];
      const D3& w = r.hit.w;
      p.covered = true;
      p.back = r.back;
      p.triangle = r.tri;
      const Ray ray = cam.ray(sx, sy);
      p.position = ray.origin + r.hit.t * ray.dir;
      p.view_depth = cam.viewDepth(p.position);
      D3 nrm = w.x * t.v[0].n + w.y * t.v[1].n + w.z * t.v[2].n;
      nrm = glm::length(nrm) > 0.0 ? glm::normalize(nrm) : faceNormal(t);
      p.normal = r.back ? -nrm : nrm;  // two-sided lighting
      Unsure mu;
      p.k = texturedCoefficients(scene, t, w, tracer.footprint(t, w, sx, sy), mu);
      p.material_unsure = mu.set;
      const D3 v = cam.viewDir(p.position);
      for (RefImage& img : f.images) {
        Unsure u;
        u.set = mu.set;
        switch (img.variant) {
          case Variant::Phong: img.rgb[i] = shade(p.position, p.normal, v, p.k, rig, lo, u); break;
          case Variant::Toon: img.rgb[i] = shade(p.position, p.normal, v, p.k, rig, toon, u); break;
          case Variant::Gouraud: {
            auto it = gouraud.find(r.tri);
            if (it == gouraud.end()) it = gouraud.emplace(r.tri, gouraudColours(scene, t, cam, rig, lo)).first;
            const D3* c = r.back ? it->second.back : it->second.front;
            img.rgb[i] = w.x * c[0] + w.y * c[1] + w.z * c[2];
            u.set = it->second.unsure;
            break;
          }
          case Variant::Flat: {
            auto it = flat.find(r.tri);
            if (it == flat.end()) it = flat.emplace(r.tri, flatColour(scene, t, cam, rig, lo)).first;
            img.rgb[i] = r.back ? it->second.back : it->second.front;
            u.set = it->second.unsure;
            break;
          }
        }
        img.unsure[i] = u.set;
      }
    }
  }

  for (RefImage& img : f.images) {
    if (img.variant != Variant::Toon) continue;
    std::vector<OutlineInput> in(n);
    for (size_t i = 0; i < n; ++i) in[i] = {f.px[i].covered, f.px[i].ambiguous, f.px[i].view_depth, f.px[i].normal};
    std::vector<char> unsure;
    const std::vector<char> paint = toonOutlines(in, s.width, s.height, s.outline, unsure);
    for (size_t i = 0; i < n; ++i) {
      if (paint[i]) img.rgb[i] = D3(0.0);
      img.unsure[i] = img.unsure[i] || unsure[i];
    }
  }
  return f;
}

}  // namespace reference

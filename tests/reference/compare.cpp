#include "compare.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace reference {

namespace {

tessera::ShadingVariant libraryVariant(Variant v) {
  switch (v) {
    case Variant::Gouraud: return tessera::ShadingVariant::Gouraud;
    case Variant::Flat: return tessera::ShadingVariant::Flat;
    case Variant::Toon: return tessera::ShadingVariant::Toon;
    case Variant::Phong:
    default: return tessera::ShadingVariant::Phong;
  }
}

const char* variantLabel(Variant v) {
  switch (v) {
    case Variant::Gouraud: return "gouraud";
    case Variant::Flat: return "flat";
    case Variant::Toon: return "toon";
    case Variant::Phong:
    default: return "phong";
  }
}

// The worst error of one quantity, and how many pixels exceeded it.
struct Worst {
  const char* name;
  double worst = 0;  // error / allowed
  size_t over = 0;
  int x = -1, y = -1;
  std::string detail;
  void add(double err, double allowed, int px, int py, const std::string& what) {
    const double ratio = allowed > 0 ? err / allowed : (err > 0 ? 1e30 : 0);
    if (ratio > 1.0) ++over;
    if (ratio > worst) {
      worst = ratio;
      x = px;
      y = py;
      detail = what;
    }
  }
};

std::string show(const D3& v) {
  std::ostringstream s;
  s.precision(9);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

D3 get(const tessera::Plane3& p, size_t i) { return D3(p.x[i], p.y[i], p.z[i]); }

double relErr(const D3& a, const D3& b, double abs_floor) {
  double e = 0;
  for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(a[c] - b[c]) / (std::abs(b[c]) + abs_floor));
  return e;
}

}  // namespace

tessera::RenderSettings librarySettings(const RefSettings& s) {
  tessera::RenderSettings r;
  r.width = s.width;
  r.height = s.height;
  r.variants.clear();
  for (Variant v : s.variants) r.variants.push_back(libraryVariant(v));
  r.shading.specular = s.blinn ? tessera::SpecularModel::BlinnPhong : tessera::SpecularModel::Phong;
  r.shading.blinn_scale = float(s.blinn_scale);
  r.shading.ambient = s.gl_ambient ? tessera::AmbientMode::OpenGL : tessera::AmbientMode::Seed;
  r.shading.toon.bands = s.toon_bands;
  r.shading.toon.outline_width = s.outline.width;
  r.shading.toon.depth_threshold = float(s.outline.depth);
  r.shading.toon.normal_threshold = float(s.outline.normal);
  r.default_lights = s.default_lights;
  r.default_camera = s.default_camera;
  return r;
}

void compareFrames(const tessera::Frame& lib, const RefFrame& ref, const Tolerances& tol,
                   const std::string& what) {
  const tessera::GBuffer& gb = lib.gbuffer;
  ASSERT_EQ(gb.width, ref.width) << what;
  ASSERT_EQ(gb.height, ref.height) << what;
  const size_t n = ref.px.size();
  size_t ambiguous = 0, coverage_wrong = 0, covered = 0, compared = 0;
  std::string first_coverage;
  Worst position{"position"}, depth{"view depth"}, normal{"normal"};
  Worst ka{"ka"}, kd{"kd"}, ks{"ks"}, ke{"ke"}, shininess{"shininess"};
  for (size_t i = 0; i < n; ++i) {
    const RefPixel& r = ref.px[i];
    const int x = int(i % size_t(ref.width)), y = int(i / size_t(ref.width));
    if (r.ambiguous) {
      ++ambiguous;
      continue;
    }
    const uint32_t vis = gb.visibility[i];
    const bool lib_covered = tessera::isCovered(vis);
    if (lib_covered != r.covered || (r.covered && tessera::isBackFace(vis) != r.back)) {
      if (coverage_wrong++ == 0) {
        first_coverage = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): library " +
                         (lib_covered ? (tessera::isBackFace(vis) ? "back face" : "front face") : "empty") +
                         ", reference " + (r.covered ? (r.back ? "back face" : "front face") : "empty");
      }
      continue;
    }
    if (!r.covered) continue;
    ++covered;
    const double dist = std::max(r.view_depth, 1.0);
    position.add(glm::length(get(gb.position, i) - r.position), tol.position * dist, x, y,
                 show(get(gb.position, i)) + " vs " + show(r.position));
    depth.add(std::abs(double(gb.view_depth[i]) - r.view_depth), tol.position * dist, x, y,
              std::to_string(gb.view_depth[i]) + " vs " + std::to_string(r.view_depth));
    normal.add(glm::length(get(gb.normal, i) - r.normal), tol.normal, x, y,
               show(get(gb.normal, i)) + " vs " + show(r.normal));
    if (!r.material_unsure) {
      const double f = tol.coefficient;  // relative, with an absolute floor of 1e-3
      // From the per-pixel planes or the material table, whichever the frame has.
      const tessera::SurfaceCoefficients c = gb.coefficients(i);
      const D3 cka(c.ka), ckd(c.kd), cks(c.ks), cke(c.ke);
      ka.add(relErr(cka, r.k.ka, 1e-3), f, x, y, show(cka) + " vs " + show(r.k.ka));
      kd.add(relErr(ckd, r.k.kd, 1e-3), f, x, y, show(ckd) + " vs " + show(r.k.kd));
      ks.add(relErr(cks, r.k.ks, 1e-3), f, x, y, show(cks) + " vs " + show(r.k.ks));
      ke.add(relErr(cke, r.k.ke, 1e-3), f, x, y, show(cke) + " vs " + show(r.k.ke));
      shininess.add(std::abs(c.shininess - r.k.shininess) / r.k.shininess, f, x, y,
                    std::to_string(c.shininess) + " vs " + std::to_string(r.k.shininess));
    }
  }
  const bool verbose = std::getenv("REFERENCE_VERBOSE") != nullptr;
  if (verbose) {
    std::printf("%s: %zu px, %zu covered compared, %zu ambiguous, %zu coverage wrong\n", what.c_str(), n,
                covered, ambiguous, coverage_wrong);
    for (const Worst* w : {&position, &depth, &normal, &ka, &kd, &ks, &ke, &shininess})
      std::printf("  %-10s worst %.3g of tolerance at (%d, %d) %s\n", w->name, w->worst, w->x, w->y,
                  w->detail.c_str());
  }
  EXPECT_EQ(coverage_wrong, 0u) << what << ": coverage or facing differs at " << coverage_wrong
                                << " pixels the reference is sure of; first " << first_coverage;
  for (const Worst* w : {&position, &depth, &normal, &ka, &kd, &ks, &ke, &shininess}) {
    EXPECT_LE(w->worst, 1.0) << what << ": " << w->name << " off at " << w->over << " pixels, worst "
                             << w->worst << "x the tolerance at (" << w->x << ", " << w->y
                             << "): library vs reference " << w->detail;
  }

  for (const RefImage& img : ref.images) {
    const tessera::RgbaImage* li = lib.image(libraryVariant(img.variant));
    ASSERT_NE(li, nullptr) << what;
    Worst colour{variantLabel(img.variant)};
    size_t skipped = 0, cmp = 0;
    for (size_t i = 0; i < n; ++i) {
      const RefPixel& r = ref.px[i];
      const int x = int(i % size_t(ref.width)), y = int(i / size_t(ref.width));
      if (r.ambiguous || img.unsure[i]) {
        ++skipped;
        continue;
      }
      const D3 lc(li->r[i], li->g[i], li->b[i]);
      const double alpha = li->a[i];
      EXPECT_EQ(alpha, r.covered ? 1.0 : 0.0) << what << " alpha at " << x << "," << y;
      double err = 0;
      for (int c = 0; c < 3; ++c) {
        err = std::max(err, std::abs(lc[c] - img.rgb[i][c]) / (tol.colour_abs + tol.colour_rel * std::abs(img.rgb[i][c])));
      }
      colour.add(err, 1.0, x, y, show(lc) + " vs " + show(img.rgb[i]));
      ++cmp;
    }
    compared = std::max(compared, cmp);
    if (verbose) {
      double peak = 0;
      for (const D3& c : img.rgb) peak = std::max(peak, std::max(c.x, std::max(c.y, c.z)));
      std::printf("  image %-8s worst %.3g of tolerance at (%d, %d) %s; %zu skipped, %zu compared, peak %.3g\n",
                  colour.name, colour.worst, colour.x, colour.y, colour.detail.c_str(), skipped, cmp, peak);
    }
    EXPECT_LE(colour.worst, 1.0) << what << ": " << colour.name << " image off at " << colour.over
                                 << " pixels, worst " << colour.worst << "x the tolerance at ("
                                 << colour.x << ", " << colour.y << "): library vs reference "
                                 << colour.detail;
    EXPECT_LE(double(skipped), tol.max_skipped * double(n))
        << what << ": " << colour.name << ": " << skipped << " of " << n << " pixels unsure or ambiguous";
  }
  EXPECT_GE(double(covered), tol.min_compared * double(n))
      << what << ": only " << covered << " covered pixels compared of " << n;
  EXPECT_LE(double(ambiguous), tol.max_skipped * double(n)) << what << ": " << ambiguous << " ambiguous";
}

void renderAndCompare(const tessera::Scene& scene, const RefSettings& s, const Tolerances& tol,
                      const std::string& what) {
  tessera::Expected<tessera::Frame> lib = tessera::render(scene, librarySettings(s));
  ASSERT_TRUE(lib.ok()) << what << ": " << lib.error().message;
  const RefFrame ref = renderReference(scene, s);
  compareFrames(*lib, ref, tol, what);
}

}  // namespace reference

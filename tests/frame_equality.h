// Two frames (or two G-buffers) equal bit for bit: every G-buffer plane, the light counts and
// every variant's image (the renderer and large-buffer tests compare fresh,
// reused and differently allocated renders this way).
#pragma once

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include <tessera/renderer.h>

namespace tessera {

template <class T>
bool samePlane(const Plane<T>& a, const Plane<T>& b) {
  // memcmp may not be handed the null data of empty planes.
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

inline bool samePlane3(const Plane3& a, const Plane3& b) {
  return samePlane(a.x, b.x) && samePlane(a.y, b.y) && samePlane(a.z, b.z);
}

// Every plane of two G-buffers, bit for bit, naming the plane that differs.
inline void expectSameGBuffer(const GBuffer& g, const GBuffer& w, const std::string& what) {
  ASSERT_EQ(g.width, w.width) << what;
  ASSERT_EQ(g.height, w.height) << what;
  EXPECT_TRUE(samePlane(g.depth, w.depth)) << what << ": depth";
  EXPECT_TRUE(samePlane(g.visibility, w.visibility)) << what << ": visibility";
  EXPECT_TRUE(samePlane(g.view_depth, w.view_depth)) << what << ": view depth";
  EXPECT_TRUE(samePlane3(g.position, w.position)) << what << ": position";
  EXPECT_TRUE(samePlane3(g.normal, w.normal)) << what << ": normal";
  EXPECT_TRUE(samePlane(g.material, w.material)) << what << ": material";
  EXPECT_EQ(g.material_coefficients.size(), w.material_coefficients.size()) << what;
  if (g.material_coefficients.size() == w.material_coefficients.size() &&
      !g.material_coefficients.empty()) {
    EXPECT_EQ(std::memcmp(g.material_coefficients.data(), w.material_coefficients.data(),
                          g.material_coefficients.size() * sizeof(SurfaceCoefficients)),
              0)
        << what << ": material coefficients";
  }
  EXPECT_TRUE(samePlane3(g.ka, w.ka)) << what << ": ka";
  EXPECT_TRUE(samePlane3(g.kd, w.kd)) << what << ": kd";
  EXPECT_TRUE(samePlane3(g.ks, w.ks)) << what << ": ks";
  EXPECT_TRUE(samePlane3(g.ke, w.ke)) << what << ": ke";
  EXPECT_TRUE(samePlane3(g.gouraud, w.gouraud)) << what << ": gouraud";
  EXPECT_TRUE(samePlane(g.shininess, w.shininess)) << what << ": shininess";
}

inline void expectSameFrame(const Frame& got, const Frame& want, const std::string& what) {
  expectSameGBuffer(got.gbuffer, want.gbuffer, what);
  EXPECT_TRUE(samePlane(got.light_count, want.light_count)) << what << ": light count";
  ASSERT_EQ(got.images.size(), want.images.size()) << what;
  for (size_t i = 0; i < got.images.size(); ++i) {
    const RgbaImage& a = got.images[i].image;
    const RgbaImage& b = want.images[i].image;
    const std::string name = what + ": " + std::string(variantName(want.images[i].variant));
    EXPECT_EQ(got.images[i].variant, want.images[i].variant) << name;
    EXPECT_TRUE(samePlane(a.r, b.r) && samePlane(a.g, b.g) && samePlane(a.b, b.b) &&
                samePlane(a.a, b.a))
        << name;
  }
}

}  // namespace tessera

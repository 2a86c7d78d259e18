// SHADING.md's per-light factors (attenuation, influence radius, spot cone),
// the sum I(p) at one surface point, the toon quantizers and the vector
// helpers. Every expected value is written out here from SHADING.md's
// formulas in double precision; nothing expected is computed by the code
// under test.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <tessera/light.h>
#include <tessera/math.h>
#include "lighting/light_terms.h"
#include "lighting/shade_point.h"
#include <tessera/shading.h>
#include "lighting/vectors.h"

namespace tessera {
namespace {

constexpr double kRel = 1e-5;
constexpr double kPiD = 3.14159265358979323846;
constexpr double kCutoff = 1.0 / 1024.0;
constexpr double kInfD = std::numeric_limits<double>::infinity();

double Rad(double degrees) { return degrees * kPiD / 180.0; }

// got == want within `rel` relative; exactly 0 when want is 0.
void ExpectRel(double got, double want, double rel, const std::string& what) {
  if (want == 0.0) {
    EXPECT_EQ(got, 0.0) << what;
  } else {
    EXPECT_NEAR(got, want, rel * std::abs(want)) << what;
  }
}

void ExpectColor(const Vec3& got, const DVec3& want, double rel, const std::string& what) {
  ExpectRel(got.x, want.x, rel, what + " [r]");
  ExpectRel(got.y, want.y, rel, what + " [g]");
  ExpectRel(got.z, want.z, rel, what + " [b]");
}

Vec3 F(const DVec3& v) { return Vec3(float(v.x), float(v.y), float(v.z)); }
DVec3 D(const Vec3& v) { return DVec3(v.x, v.y, v.z); }

// Unit vector in the xz-plane, `theta` radians from +z toward +x.
DVec3 Dir(double theta) { return DVec3(std::sin(theta), 0.0, std::cos(theta)); }

// f_att(d) = 1/(a + b d + c d^2), times clamp(1 - (d/R)^4, 0, 1)^2 for finite R (SHADING.md).
double Att(const DVec3& abc, double range, double d) {
  double f = 1.0 / (abc.x + abc.y * d + abc.z * d * d);
  if (std::isfinite(range)) {
    const double w = std::clamp(1.0 - std::pow(d / range, 4.0), 0.0, 1.0);
    f *= w * w;
  }
  return f;
}

// The spot factor of SHADING.md.
double Spot(double cos_t, double cos_i, double cos_o, double e, bool hard) {
  double cone;
  if (hard) {
    cone = cos_t >= cos_o ? 1.0 : 0.0;
  } else {
    const double t = std::clamp((cos_t - cos_o) / (cos_i - cos_o), 0.0, 1.0);
    cone = t * t;
  }
  return cone * std::pow(std::max(cos_t, 0.0), e);  // std::pow(0, 0) == 1
}

double MaxOf(const Vec3& a, const Vec3& b) {
  return std::max({double(a.x), double(a.y), double(a.z), double(b.x), double(b.y),
                   double(b.z)});
}

// The surface used by the ShadePoint tables: p off the origin (catches q - p
// sign errors), n = +z, viewer `psi` radians on the other side of n from the
// light, so with the light at angle phi: l.n = cos phi, r.v = cos(phi - psi),
// n.h = cos((phi - psi) / 2).
const DVec3 kP(1.0, 2.0, 3.0);
const DVec3 kKa(0.1, 0.2, 0.3), kKd(0.7, 0.5, 0.3), kKs(0.4, 0.6, 0.8), kKe(0.05, 0.0, 0.02);
const DVec3 kLd(1.0, 0.8, 0.6), kLs(0.9, 1.0, 0.5), kLa(0.3, 0.2, 0.1);

SurfacePoint MakeSurface(double psi, double alpha, DVec3 ka, DVec3 kd, DVec3 ks, DVec3 ke) {
  SurfacePoint sp;
  sp.position = F(kP);
  sp.normal = Vec3(0.0f, 0.0f, 1.0f);
  sp.view = F(Dir(-psi));
  sp.ka = F(ka);
  sp.kd = F(kd);
  sp.ks = F(ks);
  sp.ke = F(ke);
  sp.shininess = float(alpha);
  return sp;
}

Light PointLightAt(double phi, double d, DVec3 abc) {
  Light light;
  light.type = LightType::Point;
  light.position = F(kP + d * Dir(phi));
  light.attenuation = F(abc);
  light.diffuse = F(kLd);
  light.specular = F(kLs);
  light.ambient = Vec3(0.0f);
  return light;
}

// ---------------------------------------------------------------------------
// Attenuation

struct AttRow {
  double a, b, c, range, d;
  const char* note;
};

TEST(LightTerms, AttenuationIsInverseQuadraticTimesRangeWindow) {
  const double inf = std::numeric_limits<double>::infinity();
  const AttRow rows[] = {
      // f_att = 1/(a + b d + c d^2), no range.
      {1.0, 0.0, 0.0, inf, 5.0, "defaults a=1,b=c=0: f_att = 1"},
      {1.0, 1.0, 0.0, inf, 2.0, "linear: 1/(1+2)"},
      {1.0, 0.5, 0.25, inf, 4.0, "quadratic: 1/(1+2+4)"},
      {0.5, 0.1, 0.01, inf, 10.0, "1/(0.5+1+1)"},
      {2.0, 0.0, 1.0, inf, 0.5, "1/(2+0.25)"},
      {0.0, 0.0, 1.0, inf, 3.0, "pure inverse square 1/9"},
      {1.0, 0.0, 0.0, inf, 1e4, "no range: constant out to any distance"},
      // "if a range R is given: f_att(d) *= clamp(1 - (d/R)^4, 0, 1)^2".
      {1.0, 0.0, 0.0, 8.0, 2.0, "window only, d/R = 1/4"},
      {1.0, 0.0, 0.0, 8.0, 4.0, "window only, d/R = 1/2"},
      {1.0, 0.5, 0.25, 10.0, 7.5, "window times quadratic, d/R = 3/4"},
      {0.5, 0.1, 0.01, 20.0, 18.0, "window times quadratic, d/R = 0.9"},
      {1.0, 0.0, 1.0, 3.0, 0.0, "d = 0: window is 1"},
  };
  for (const AttRow& row : rows) {
    const double want = Att(DVec3(row.a, row.b, row.c), row.range, row.d);
    const float got = attenuation(Vec3(float(row.a), float(row.b), float(row.c)),
                                  float(row.range), float(row.d));
    ExpectRel(got, want, kRel, row.note);
  }
}

TEST(LightTerms, AttenuationIsExactlyZeroAtAndBeyondRange) {
  // "(0 beyond R)": the window clamp(1 - (d/R)^4, 0, 1)^2 is 0 for d >= R.
  const float ranges[] = {0.5f, 1.0f, 3.0f, 10.0f, 100.0f};
  const float beyond[] = {1.0f, 1.0001f, 1.5f, 2.0f, 1000.0f};
  for (float r : ranges) {
    for (float k : beyond) {
      EXPECT_EQ(attenuation(Vec3(1.0f, 0.5f, 0.25f), r, r * k), 0.0f) << "R=" << r << " d=" << k
                                                                        << "R";
    }
  }
}

// ---------------------------------------------------------------------------
// Influence radius


// Smallest d with m / (a + b d + c d^2) <= 1/1024, i.e. a + b d + c d^2 >= 1024 m.
double ClosedFormRadius(double m, DVec3 abc) {
  const double a = abc.x, b = abc.y, c = abc.z, target = 1024.0 * m;
  if (a >= target) return 0.0;
  if (c > 0.0) return (-b + std::sqrt(b * b + 4.0 * c * (target - a))) / (2.0 * c);
  if (b > 0.0) return (target - a) / b;
  return std::numeric_limits<double>::infinity();
}

TEST(LightTerms, InfluenceRadiusClosedForms) {
  const double inf = std::numeric_limits<double>::infinity();
  struct Row {
    DVec3 ld, ls, abc;
    double range, want;
    const char* note;
  };
  const Row rows[] = {
      // c > 0: d = (-b + sqrt(b^2 + 4c(1024 m - a))) / 2c.
      {DVec3(1.0), DVec3(1.0), DVec3(1, 0, 1), inf, std::sqrt(1023.0), "c>0: sqrt(1023)"},
      {DVec3(0.5, 0.2, 0.1), DVec3(0.8, 0.3, 0.3), DVec3(1, 0.5, 0.25), inf,
       (-0.5 + std::sqrt(0.25 + 4 * 0.25 * (1024 * 0.8 - 1))) / 0.5, "c>0, m = Ls.r = 0.8"},
      {DVec3(0.1, 3.0, 0.2), DVec3(0.0), DVec3(0.5, 2.0, 0.01), inf,
       (-2.0 + std::sqrt(4.0 + 4 * 0.01 * (1024 * 3.0 - 0.5))) / 0.02, "c>0, m = Ld.g = 3"},
      // c = 0, b > 0: d = (1024 m - a) / b.
      {DVec3(1.0), DVec3(1.0), DVec3(1, 2, 0), inf, 1023.0 / 2.0, "c=0: (1024-1)/2"},
      {DVec3(0.25), DVec3(0.5, 0.0, 0.0), DVec3(2, 0.5, 0), inf, (512.0 - 2.0) / 0.5,
       "c=0, m = Ls.r = 0.5"},
      // b = c = 0: infinite.
      {DVec3(1.0), DVec3(1.0), DVec3(1, 0, 0), inf, inf, "b=c=0: infinite"},
      // a >= 1024 max(Ld, Ls): 0.
      {DVec3(1.0), DVec3(1.0), DVec3(2048, 1, 1), inf, 0.0, "a = 2048 > 1024 m: 0"},
      {DVec3(1.0), DVec3(0.5), DVec3(1024, 0, 1), inf, 0.0, "a = 1024 m exactly: 0"},
      {DVec3(0.5), DVec3(0.25), DVec3(600, 0, 0), inf, 0.0, "a = 600 > 512: 0"},
      // "capped at R when a range is given".
      {DVec3(1.0), DVec3(1.0), DVec3(1, 0, 1), 10.0, 10.0, "c>0 capped at R = 10"},
      {DVec3(1.0), DVec3(1.0), DVec3(1, 0, 1), 40.0, std::sqrt(1023.0), "R = 40 > radius"},
      {DVec3(1.0), DVec3(1.0), DVec3(1, 0, 0), 50.0, 50.0, "b=c=0 with R: R"},
      {DVec3(1.0), DVec3(1.0), DVec3(2048, 0, 0), 50.0, 0.0, "a too large with R: 0"},
  };
  for (const Row& row : rows) {
    Light light;
    light.type = LightType::Point;
    light.diffuse = F(row.ld);
    light.specular = F(row.ls);
    light.attenuation = F(row.abc);
    light.range = float(row.range);
    const float got = influenceRadius(light);
    if (std::isinf(row.want)) {
      EXPECT_TRUE(std::isinf(got) && got > 0) << row.note << ": got " << got;
    } else {
      ExpectRel(got, row.want, kRel, row.note);
    }
    // The same light as a spot has the same radius (spot data plays no part).
    light.type = LightType::Spot;
    EXPECT_EQ(influenceRadius(light), got) << row.note << " (spot)";
  }
}

TEST(LightTerms, InfluenceRadiusIgnoresAmbientColour) {
  // "Ambient terms play no part in the radius."
  Light light;
  light.diffuse = Vec3(0.5f);
  light.specular = Vec3(0.25f);
  light.attenuation = Vec3(1.0f, 0.0f, 1.0f);
  light.ambient = Vec3(0.0f);
  const float without = influenceRadius(light);
  light.ambient = Vec3(100.0f);
  EXPECT_EQ(influenceRadius(light), without);
  ExpectRel(without, std::sqrt(512.0 - 1.0), kRel, "sqrt(1024*0.5 - 1)");
}

// Random lights, fixed seed: max(Ld, Ls) f_att(radius) = 1/1024 when the range
// does not cap it; the contribution at 1.01 radius is below 1/1024, at 0.99
// radius above (radius is the *smallest* such d).
TEST(LightTerms, InfluenceRadiusIsWhereBrightestChannelFallsToCutoff) {
  std::mt19937 rng(20240611u);
  std::uniform_real_distribution<double> ua(0.2, 4.0), ub(0.0, 2.0), uc(0.0, 1.0), uch(0.0, 8.0),
      ur(0.2, 2.0);
  for (int i = 0; i < 500; ++i) {
    Light light;
    light.type = i % 2 == 0 ? LightType::Point : LightType::Spot;
    double a = ua(rng), b = ub(rng), c = uc(rng);
    if (i % 3 == 0) c = 0.0;
    if (i % 5 == 0) b = 0.0;
    if (b == 0.0 && c == 0.0) c = 0.5;
    light.attenuation = Vec3(float(a), float(b), float(c));
    light.diffuse = Vec3(float(uch(rng)), float(uch(rng)), float(uch(rng)));
    light.specular = Vec3(float(uch(rng)), float(uch(rng)), float(uch(rng)));
    light.diffuse.y = std::max(light.diffuse.y, 0.05f);
    const DVec3 abc = D(light.attenuation);
    const double m = MaxOf(light.diffuse, light.specular);
    const bool ranged = i % 4 == 3;
    const double uncapped = ClosedFormRadius(m, abc);
    if (ranged) light.range = float(ur(rng) * uncapped);
    const double range = light.range;
    const double radius = influenceRadius(light);
    const std::string what = "light " + std::to_string(i);
    ASSERT_TRUE(std::isfinite(radius) && radius > 0.0) << what;
    ExpectRel(radius, std::min(uncapped, range), kRel, what + " closed form");
    // The radius comes "from the quadratic alone"; the range window only lowers it further.
    auto quadratic = [&](double d) { return m * Att(abc, kInfD, d); };
    auto contribution = [&](double d) { return m * Att(abc, range, d); };
    if (uncapped < range) {
      EXPECT_NEAR(quadratic(radius) / kCutoff, 1.0, 1e-3) << what;
      EXPECT_GT(quadratic(0.99 * radius), kCutoff) << what;
    }
    EXPECT_LT(contribution(1.01 * radius), kCutoff) << what;
  }
}

// ---------------------------------------------------------------------------
// Spot factor

struct SpotRow {
  double theta_deg, inner_deg, outer_deg, e;
  const char* note;
};

TEST(LightTerms, SpotFactorMatchesConeTimesCosinePower) {
  const SpotRow rows[] = {
      // cone = clamp((cos t - cos to)/(cos ti - cos to), 0, 1)^2 (ti < to).
      {20.0, 10.0, 40.0, 0.0, "between cones, e = 0"},
      {30.0, 10.0, 40.0, 0.0, "between cones, nearer the outer edge"},
      {15.0, 10.0, 40.0, 0.0, "between cones, nearer the inner edge"},
      {25.0, 0.0, 45.0, 0.0, "defaults ti = 0, to = pi/4"},
      {60.0, 30.0, 90.0, 0.0, "wide cone"},
      // spot = cone * max(cos t, 0)^e.
      {20.0, 10.0, 40.0, 2.0, "between cones, e = 2"},
      {5.0, 10.0, 40.0, 8.0, "inside inner cone, e = 8: cos^8"},
      {0.0, 10.0, 40.0, 3.5, "on axis, e = 3.5: 1"},
      {35.0, 0.0, 60.0, 1.5, "e = 1.5"},
      {110.0, 0.0, 150.0, 2.0, "cos t < 0 inside a very wide cone: max(cos, 0)^2 = 0"},
      {100.0, 0.0, 150.0, 0.0, "cos t < 0 inside a very wide cone, e = 0: 0^0 = 1"},
  };
  for (const SpotRow& row : rows) {
    const float ct = float(std::cos(Rad(row.theta_deg)));
    const float ci = float(std::cos(Rad(row.inner_deg)));
    const float co = float(std::cos(Rad(row.outer_deg)));
    const double want = Spot(ct, ci, co, row.e, false);
    ExpectRel(spotFactor(ct, ci, co, float(row.e), false), want, kRel, row.note);
  }
}

TEST(LightTerms, SpotConeIsZeroOutsideOuterAngle) {
  // clamp(...) = 0 for cos t <= cos to: exactly 0, whatever e.
  for (double outer : {20.0, 45.0, 80.0}) {
    for (double excess : {0.5, 5.0, 30.0, 100.0}) {
      for (float e : {0.0f, 1.0f, 5.0f}) {
        const float ct = float(std::cos(Rad(outer + excess)));
        EXPECT_EQ(spotFactor(ct, float(std::cos(Rad(5.0))), float(std::cos(Rad(outer))), e,
                             false),
                  0.0f)
            << "outer " << outer << " theta " << outer + excess << " e " << e;
      }
    }
  }
}

TEST(LightTerms, SpotConeIsExactlyOneInsideInnerAngle) {
  // clamp(...) = 1 for cos t >= cos ti; with e = 0 the factor is exactly 1.
  for (double inner : {5.0, 20.0, 40.0}) {
    for (double frac : {0.0, 0.3, 0.9, 1.0}) {
      const float ct = float(std::cos(Rad(inner * frac)));
      EXPECT_EQ(spotFactor(ct, float(std::cos(Rad(inner))), float(std::cos(Rad(inner + 15.0))),
                           0.0f, false),
                1.0f)
          << "inner " << inner << " theta " << inner * frac;
    }
  }
}

TEST(LightTerms, HardEdgedSpotIsOneInsideOuterConeAndZeroOutside) {
  // "cone = (cos t >= cos to) ? 1 : 0 (ti >= to)".
  struct Row {
    double theta_deg, outer_deg, e;
    float want;
    const char* note;
  };
  const Row rows[] = {
      {0.0, 30.0, 0.0, 1.0f, "on axis"},
      {29.0, 30.0, 0.0, 1.0f, "just inside the outer cone"},
      {31.0, 30.0, 0.0, 0.0f, "just outside the outer cone"},
      {90.0, 30.0, 0.0, 0.0f, "far outside"},
      {90.0, 100.0, 0.0, 1.0f, "cos t = 0 inside a wide cone, e = 0: 0^0 = 1"},
      {95.0, 100.0, 0.0, 1.0f, "cos t < 0 inside a wide cone, e = 0: max(cos,0)^0 = 1"},
      {95.0, 100.0, 2.0, 0.0f, "cos t < 0 inside a wide cone, e = 2: 0"},
  };
  for (const Row& row : rows) {
    const float ct = float(std::cos(Rad(row.theta_deg)));
    const float co = float(std::cos(Rad(row.outer_deg)));
    // ti = to and ti > to are both hard-edged.
    EXPECT_EQ(spotFactor(ct, co, co, float(row.e), true), row.want) << row.note;
    EXPECT_EQ(spotFactor(ct, float(std::cos(Rad(row.outer_deg + 10.0))), co, float(row.e), true),
              row.want)
        << row.note;
  }
  // On the edge, cos t = cos to: "cos t >= cos to" is inside (hard), clamp(0)^2 = 0 (soft).
  for (float co : {0.5f, float(std::cos(Rad(30.0))), 0.0f}) {
    EXPECT_EQ(spotFactor(co, co, co, 0.0f, true), 1.0f) << "hard edge at cos " << co;
    EXPECT_EQ(spotFactor(co, 1.0f, co, 0.0f, false), 0.0f) << "soft edge at cos " << co;
  }
  // Inside the cone with e > 0: exactly cos^e (cone = 1).
  const float ct = float(std::cos(Rad(20.0)));
  ExpectRel(spotFactor(ct, 0.5f, 0.5f, 3.0f, true), std::pow(double(ct), 3.0), kRel, "cos^3");
}

// ---------------------------------------------------------------------------
// prepareLights

TEST(LightTerms, PrepareLightsFoldsAmbientPerMode) {
  Light amb;
  amb.type = LightType::Ambient;
  amb.ambient = Vec3(0.1f, 0.2f, 0.3f);
  Light point = PointLightAt(0.0, 2.0, DVec3(1, 0, 0));
  point.ambient = Vec3(0.01f, 0.02f, 0.04f);
  Light spot = point;
  spot.type = LightType::Spot;
  spot.ambient = Vec3(0.5f, 0.0f, 0.25f);
  spot.inner_cone = 0.6f;
  spot.outer_cone = 0.5f;  // ti >= to: hard-edged
  spot.direction = Vec3(0.0f, 0.0f, -2.0f);
  Light distant;
  distant.type = LightType::Distant;
  distant.ambient = Vec3(0.125f);
  const Vec3 scene(0.5f, 0.25f, 0.125f);
  const std::vector<Light> lights = {amb, point, spot, distant};

  const LightSet seed = prepareLights(lights, scene, AmbientMode::Seed);
  // "ambient lights add to La_scene"; Seed A_i = 1 folds every La_i in as well.
  ExpectColor(seed.ambient, D(scene) + D(amb.ambient) + D(point.ambient) + D(spot.ambient) +
                                D(distant.ambient),
              kRel, "seed ambient");
  ASSERT_EQ(seed.lights.size(), 3u);  // ambient lights are folded away
  EXPECT_TRUE(seed.lights[1].hard_edged);
  EXPECT_FALSE(seed.lights[0].hard_edged);  // defaults ti = 0 < to = pi/4
  ExpectRel(seed.lights[1].cos_outer, std::cos(0.5), kRel, "cos to");
  ExpectRel(seed.lights[1].direction.z, -1.0, kRel, "axis normalized");

  const LightSet gl = prepareLights(lights, scene, AmbientMode::OpenGL);
  ExpectColor(gl.ambient, D(scene) + D(amb.ambient), kRel, "opengl ambient");
  EXPECT_EQ(gl.ambient_mode, AmbientMode::OpenGL);
  EXPECT_EQ(gl.lights.size(), 3u);
}

// ---------------------------------------------------------------------------
// shadePoint

struct DirectRow {
  double phi_deg, psi_deg, d;
  DVec3 abc;
  double range, alpha;
  const char* note;
};

const double kInf = std::numeric_limits<double>::infinity();

// Rows shared by the diffuse and specular tables: light at angle phi from n,
// distance d; viewer at -psi.
const DirectRow kDirectRows[] = {
    {0.0, 0.0, 1.0, DVec3(1, 0, 0), kInf, 1.0, "overhead, no attenuation"},
    {30.0, 10.0, 2.0, DVec3(1, 0, 0), kInf, 8.0, "30 deg, no attenuation"},
    {45.0, 30.0, 3.0, DVec3(1, 0.5, 0), kInf, 4.0, "linear attenuation"},
    {60.0, 50.0, 4.0, DVec3(1, 0.5, 0.25), kInf, 16.0, "quadratic attenuation"},
    {20.0, -10.0, 1.5, DVec3(0.5, 0.1, 0.2), kInf, 2.0, "viewer on the light's side"},
    {75.0, 70.0, 2.5, DVec3(1, 0, 1), kInf, 10.0, "grazing light"},
    {40.0, 35.0, 3.0, DVec3(1, 0.2, 0.1), 6.0, 5.0, "range window d/R = 1/2"},
    {10.0, 5.0, 7.0, DVec3(1, 0, 0.05), 8.0, 3.0, "range window d/R = 7/8"},
    {50.0, -60.0, 2.0, DVec3(1, 0, 0), kInf, 4.0, "r.v < 0: no specular"},
    {50.0, -60.0, 2.0, DVec3(1, 0, 0), kInf, 0.0, "r.v < 0 with alpha = 0: 0^0 = 1"},
    {0.0, 0.0, 1.0, DVec3(1, 0, 0), kInf, 0.0, "alpha = 0: S = 1"},
    {120.0, 60.0, 2.0, DVec3(1, 0, 0), kInf, 4.0, "light below the surface: nothing"},
};

// kd Ld max(l.n, 0) f_att, ks = 0.
TEST(ShadePoint, DiffuseIsKdLdLambertTimesAttenuation) {
  for (const DirectRow& row : kDirectRows) {
    const double phi = Rad(row.phi_deg);
    Light light = PointLightAt(phi, row.d, row.abc);
    light.range = float(row.range);
    const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
    const SurfacePoint sp = MakeSurface(Rad(row.psi_deg), row.alpha, DVec3(0), kKd, DVec3(0),
                                        DVec3(0));
    const DVec3 want =
        Att(row.abc, row.range, row.d) * kKd * kLd * std::max(std::cos(phi), 0.0);
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, row.note);
  }
}

// ks Ls max(r.v, 0)^alpha f_att, zero where l.n <= 0; kd = 0.
TEST(ShadePoint, PhongSpecularIsKsLsPowReflectDotView) {
  for (const DirectRow& row : kDirectRows) {
    const double phi = Rad(row.phi_deg), psi = Rad(row.psi_deg);
    Light light = PointLightAt(phi, row.d, row.abc);
    light.range = float(row.range);
    const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
    const SurfacePoint sp = MakeSurface(psi, row.alpha, DVec3(0), DVec3(0), kKs, DVec3(0));
    const double s =
        std::cos(phi) > 0.0 ? std::pow(std::max(std::cos(phi - psi), 0.0), row.alpha) : 0.0;
    const DVec3 want = Att(row.abc, row.range, row.d) * kKs * kLs * s;
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, row.note);
  }
}

// ks Ls max(n.h, 0)^(k alpha) f_att with h = (l + v)/|l + v|, k = 4 by default.
TEST(ShadePoint, BlinnPhongUsesHalfwayAndScaledShininess) {
  for (double k : {4.0, 1.0, 2.5, 8.0}) {
    ShadingSettings settings;
    settings.specular = SpecularModel::BlinnPhong;
    if (k != 4.0) settings.blinn_scale = float(k);  // k = 4 row uses the default
    for (const DirectRow& row : kDirectRows) {
      const double phi = Rad(row.phi_deg), psi = Rad(row.psi_deg);
      Light light = PointLightAt(phi, row.d, row.abc);
      light.range = float(row.range);
      const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
      const SurfacePoint sp = MakeSurface(psi, row.alpha, DVec3(0), DVec3(0), kKs, DVec3(0));
      // n.h = cos((phi - psi) / 2): h bisects l (at +phi) and v (at -psi).
      const double s = std::cos(phi) > 0.0
                           ? std::pow(std::max(std::cos((phi - psi) / 2.0), 0.0), k * row.alpha)
                           : 0.0;
      const DVec3 want = Att(row.abc, row.range, row.d) * kKs * kLs * s;
      ExpectColor(shadePoint(sp, set, settings), want, kRel,
                  std::string(row.note) + " k=" + std::to_string(k));
    }
  }
}

TEST(ShadePoint, NoSpecularWhereLightIsBelowSurface) {
  // "S_i, zero whenever l_i.n <= 0": light below the surface at phi > 90 deg,
  // viewer at psi = phi - 40 deg, so r = 2(l.n)n - l gives r.v = cos 40 deg > 0
  // and n.h = cos 20 deg > 0; the whole direct term must still be 0.
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
    for (double phi_deg : {95.0, 100.0, 120.0}) {
      const double phi = Rad(phi_deg), psi = Rad(phi_deg - 40.0);
      ASSERT_GT(std::cos(phi - psi), 0.0);
      ShadingSettings settings;
      settings.specular = model;
      const Light light = PointLightAt(phi, 2.0, DVec3(1, 0, 0));
      const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
      const SurfacePoint sp = MakeSurface(psi, 1.0, DVec3(0), kKd, kKs, DVec3(0));
      ExpectColor(shadePoint(sp, set, settings), DVec3(0.0), kRel,
                  "phi " + std::to_string(phi_deg));
    }
  }
}

TEST(ShadePoint, EmissionAndSceneAmbientAreAdded) {
  // I = ke + ka La_scene (+ ambient lights, which "add to La_scene").
  struct Row {
    DVec3 ke, scene;
    std::vector<DVec3> ambient_lights;
    const char* note;
  };
  const Row rows[] = {
      {DVec3(0.0), DVec3(0.0), {}, "nothing: black"},
      {DVec3(0.25, 0.5, 1.0), DVec3(0.0), {}, "emission only"},
      {DVec3(0.0), DVec3(0.5, 0.25, 1.0), {}, "scene ambient only: ka La_scene"},
      {DVec3(0.1, 0.2, 0.3), DVec3(0.4, 0.5, 0.6), {}, "both"},
      {DVec3(0.1), DVec3(0.2), {DVec3(0.3, 0.0, 0.1)}, "one ambient light"},
      {DVec3(0.0), DVec3(0.0), {DVec3(0.3, 0.1, 0.2), DVec3(1.0, 2.0, 0.5)}, "two ambient lights"},
  };
  for (AmbientMode mode : {AmbientMode::Seed, AmbientMode::OpenGL}) {
    for (const Row& row : rows) {
      std::vector<Light> lights;
      DVec3 la_scene = row.scene;
      for (const DVec3& la : row.ambient_lights) {
        Light amb;
        amb.type = LightType::Ambient;
        amb.ambient = F(la);
        amb.position = F(kP + DVec3(0, 0, 1));  // position and colours Ld/Ls are irrelevant
        lights.push_back(amb);
        la_scene += la;
      }
      const LightSet set = prepareLights(lights, F(row.scene), mode);
      const SurfacePoint sp = MakeSurface(0.0, 8.0, kKa, kKd, kKs, row.ke);
      ExpectColor(shadePoint(sp, set, ShadingSettings{}), row.ke + kKa * la_scene, kRel,
                  row.note);
    }
  }
}

struct AmbientRow {
  double phi_deg, d;
  DVec3 abc;
  double range;
  LightType type;
  double spot_theta_deg;  // angle between -l and the spot axis
  const char* note;
};

// Per-light ambient with the light placed below the surface (l.n < 0, so the
// direct term is 0) and the scene ambient La_scene = (0.2, 0.1, 0.05).
const AmbientRow kAmbientRows[] = {
    {120.0, 1.0, DVec3(1, 0, 0), kInf, LightType::Point, 0.0, "near, unattenuated"},
    {120.0, 3.0, DVec3(1, 0.5, 0.25), kInf, LightType::Point, 0.0, "attenuated to 1/4.75"},
    {150.0, 20.0, DVec3(1, 0, 1), kInf, LightType::Point, 0.0, "far: f_att = 1/401"},
    {150.0, 5.0, DVec3(1, 0, 0), 10.0, LightType::Point, 0.0, "inside range window"},
    {100.0, 2.0, DVec3(1, 0.2, 0.1), kInf, LightType::Spot, 10.0, "spot between cones"},
    {100.0, 2.0, DVec3(1, 0.2, 0.1), kInf, LightType::Spot, 2.0, "spot inside inner cone"},
    {100.0, 2.0, DVec3(1, 0.2, 0.1), kInf, LightType::Spot, 45.0, "spot outside outer cone"},
    {135.0, 1.0, DVec3(1, 0, 0), kInf, LightType::Distant, 0.0, "distant: A_i = 1 always"},
};
const DVec3 kScene(0.2, 0.1, 0.05);
constexpr double kSpotInner = 5.0, kSpotOuter = 20.0, kSpotExp = 2.0;

Light AmbientRowLight(const AmbientRow& row) {
  const double phi = Rad(row.phi_deg);
  Light light = PointLightAt(phi, row.d, row.abc);
  light.type = row.type;
  light.range = float(row.range);
  light.ambient = F(kLa);
  // -l = Dir(phi + pi); the axis s is -l rotated by theta in the xz-plane.
  light.direction = F(Dir(phi + kPiD + Rad(row.spot_theta_deg)));
  if (row.type == LightType::Distant) light.direction = F(-Dir(phi));
  light.inner_cone = float(Rad(kSpotInner));
  light.outer_cone = float(Rad(kSpotOuter));
  light.spot_exponent = float(kSpotExp);
  return light;
}

double AmbientRowWeight(const AmbientRow& row) {
  if (row.type == LightType::Distant) return 1.0;
  double w = Att(row.abc, row.range, row.d);
  if (row.type == LightType::Spot) {
    w *= Spot(std::cos(Rad(row.spot_theta_deg)), std::cos(Rad(kSpotInner)),
              std::cos(Rad(kSpotOuter)), kSpotExp, false);
  }
  return w;
}

TEST(ShadePoint, SeedAmbientIsUnattenuated) {
  // Seed: A_i = 1, "the notes leave a light's ambient term unattenuated".
  for (const AmbientRow& row : kAmbientRows) {
    const LightSet set = prepareLights({AmbientRowLight(row)}, F(kScene), AmbientMode::Seed);
    const SurfacePoint sp = MakeSurface(Rad(30.0), 4.0, kKa, kKd, kKs, kKe);
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), kKe + kKa * kScene + kKa * kLa, kRel,
                row.note);
  }
}

TEST(ShadePoint, OpenGLAmbientIsAttenuatedBySpotAndDistance) {
  // OpenGL-compatible ambient: A_i = f_att(d_i) spot_i.
  for (const AmbientRow& row : kAmbientRows) {
    const LightSet set = prepareLights({AmbientRowLight(row)}, F(kScene), AmbientMode::OpenGL);
    const SurfacePoint sp = MakeSurface(Rad(30.0), 4.0, kKa, kKd, kKs, kKe);
    const DVec3 want = kKe + kKa * kScene + AmbientRowWeight(row) * kKa * kLa;
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, row.note);
  }
}

TEST(ShadePoint, DistantLightUsesMinusDirectionWithoutAttenuation) {
  // Distant: l = -s, no attenuation (its a, b, c and position play no part).
  struct Row {
    double phi_deg, psi_deg, alpha;
    const char* note;
  };
  const Row rows[] = {
      {0.0, 0.0, 4.0, "overhead"},
      {30.0, 20.0, 8.0, "30 deg"},
      {60.0, 40.0, 2.0, "60 deg"},
      {45.0, -30.0, 3.0, "viewer on the light's side"},
      {110.0, 70.0, 4.0, "from below: nothing"},
  };
  for (SpecularModel model : {SpecularModel::Phong, SpecularModel::BlinnPhong}) {
    ShadingSettings settings;
    settings.specular = model;
    for (const Row& row : rows) {
      const double phi = Rad(row.phi_deg), psi = Rad(row.psi_deg);
      Light light;
      light.type = LightType::Distant;
      light.direction = F(-Dir(phi));  // travels toward the surface
      light.position = F(kP + DVec3(100, -50, 7));
      light.attenuation = Vec3(4.0f, 3.0f, 2.0f);
      light.diffuse = F(kLd);
      light.specular = F(kLs);
      light.ambient = Vec3(0.0f);
      const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
      const SurfacePoint sp = MakeSurface(psi, row.alpha, DVec3(0), kKd, kKs, DVec3(0));
      const double ln = std::cos(phi);
      double s = 0.0;
      if (ln > 0.0) {
        s = model == SpecularModel::Phong
                ? std::pow(std::max(std::cos(phi - psi), 0.0), row.alpha)
                : std::pow(std::max(std::cos((phi - psi) / 2.0), 0.0), 4.0 * row.alpha);
      }
      const DVec3 want = kKd * kLd * std::max(ln, 0.0) + kKs * kLs * s;
      ExpectColor(shadePoint(sp, set, settings), want, kRel, row.note);
    }
  }
}

TEST(ShadePoint, SpotConeMultipliesDiffuseAndSpecular) {
  // f_att spot [kd Ld max(l.n, 0) + ks Ls S], spot from SHADING.md.
  struct Row {
    double theta_deg, inner_deg, outer_deg, e;
    bool defaults;  // use the Light defaults ti = 0, to = pi/4, e = 0
    const char* note;
  };
  const Row rows[] = {
      {0.0, 10.0, 40.0, 0.0, false, "on the axis: spot = 1"},
      {5.0, 10.0, 40.0, 0.0, false, "inside the inner cone: spot = 1"},
      {20.0, 10.0, 40.0, 0.0, false, "between cones"},
      {30.0, 10.0, 40.0, 2.0, false, "between cones, e = 2"},
      {8.0, 10.0, 40.0, 5.0, false, "inside the inner cone, e = 5: cos^5"},
      {50.0, 10.0, 40.0, 0.0, false, "outside the outer cone: 0"},
      {25.0, 40.0, 30.0, 1.0, false, "hard-edged (ti > to), inside: cos^1"},
      {35.0, 30.0, 30.0, 0.0, false, "hard-edged (ti = to), outside: 0"},
      {20.0, 0.0, 0.0, 0.0, true, "defaults: between 0 and pi/4"},
      {44.0, 0.0, 0.0, 0.0, true, "defaults: near pi/4"},
      {46.0, 0.0, 0.0, 0.0, true, "defaults: outside pi/4"},
  };
  const double phi = Rad(30.0), psi = Rad(20.0), d = 2.0, alpha = 6.0;
  const DVec3 abc(1.0, 0.2, 0.05);
  for (const Row& row : rows) {
    Light light = PointLightAt(phi, d, abc);
    light.type = LightType::Spot;
    light.direction = F(Dir(phi + kPiD + Rad(row.theta_deg)));
    double inner = 0.0, outer = kPiD / 4.0, e = 0.0;
    if (!row.defaults) {
      inner = Rad(row.inner_deg);
      outer = Rad(row.outer_deg);
      e = row.e;
      light.inner_cone = float(inner);
      light.outer_cone = float(outer);
      light.spot_exponent = float(e);
    }
    const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
    const SurfacePoint sp = MakeSurface(psi, alpha, DVec3(0), kKd, kKs, DVec3(0));
    const double spot =
        Spot(std::cos(Rad(row.theta_deg)), std::cos(inner), std::cos(outer), e, inner >= outer);
    const DVec3 lit = kKd * kLd * std::cos(phi) + kKs * kLs * std::pow(std::cos(phi - psi), alpha);
    const DVec3 want = Att(abc, kInf, d) * spot * lit;
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, row.note);
  }
}

TEST(ShadePoint, LightPastInfluenceRadiusContributesNothingButSeedAmbient) {
  // "A light contributes where d < radius"; Seed ambient (A_i = 1) is not culled.
  struct Row {
    DVec3 abc;
    double ld, ls, k;  // Ld = ld, Ls = ls (grey); light at k * radius
    const char* note;
  };
  const Row rows[] = {
      {DVec3(1, 0, 1), 1.0, 1.0, 1.01, "c > 0, just past"},
      {DVec3(1, 0, 1), 1.0, 1.0, 2.0, "c > 0, well past"},
      {DVec3(1, 2, 0), 0.5, 0.25, 1.01, "c = 0, b > 0, just past"},
      {DVec3(2, 1, 0.5), 0.25, 3.0, 1.05, "specular sets the radius"},
      {DVec3(1, 0, 1), 1.0, 1.0, 0.99, "c > 0, just inside: lit"},
      {DVec3(1, 2, 0), 0.5, 0.25, 0.98, "c = 0, just inside: lit"},
  };
  for (const Row& row : rows) {
    const double m = std::max(row.ld, row.ls);
    const double radius = ClosedFormRadius(m, row.abc);
    const double d = row.k * radius;
    Light light = PointLightAt(0.0, d, row.abc);  // overhead: l.n = 1, r.v = cos psi
    light.diffuse = Vec3(float(row.ld));
    light.specular = Vec3(float(row.ls));
    light.ambient = F(kLa);
    const LightSet set = prepareLights({light}, F(kScene), AmbientMode::Seed);
    const double psi = Rad(10.0), alpha = 2.0;
    const SurfacePoint sp = MakeSurface(psi, alpha, kKa, kKd, kKs, kKe);
    DVec3 want = kKe + kKa * (kScene + kLa);
    if (d < radius) {
      want += Att(row.abc, kInf, d) *
              (kKd * row.ld + kKs * row.ls * std::pow(std::cos(-psi), alpha));
    }
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, row.note);
  }
}

TEST(ShadePoint, LightsSum) {
  // I = ke + ka La_scene + sum_i ka La_i + sum_i f_att spot [kd Ld l.n + ks Ls S].
  const double psi = Rad(15.0), alpha = 5.0;
  const double phi1 = Rad(25.0), d1 = 2.0, phi2 = Rad(-35.0), d2 = 3.0, phi3 = Rad(50.0);
  const DVec3 abc1(1, 0.3, 0.1), abc2(0.5, 0, 0.2);
  const double theta2 = Rad(12.0);

  Light point = PointLightAt(phi1, d1, abc1);
  point.ambient = Vec3(0.05f, 0.1f, 0.0f);
  Light spot = PointLightAt(phi2, d2, abc2);
  spot.type = LightType::Spot;
  spot.direction = F(Dir(phi2 + kPiD + theta2));
  spot.inner_cone = float(Rad(5.0));
  spot.outer_cone = float(Rad(30.0));
  spot.diffuse = Vec3(0.2f, 0.4f, 1.0f);
  spot.specular = Vec3(1.0f, 0.5f, 0.25f);
  spot.ambient = Vec3(0.0f, 0.2f, 0.1f);
  Light distant;
  distant.type = LightType::Distant;
  distant.direction = F(-Dir(phi3));
  distant.diffuse = Vec3(0.3f, 0.3f, 0.6f);
  distant.specular = Vec3(0.5f);
  distant.ambient = Vec3(0.1f);

  const double spot2 = Spot(std::cos(theta2), std::cos(Rad(5.0)), std::cos(Rad(30.0)), 0, false);
  auto phong = [&](double phi) { return std::pow(std::max(std::cos(phi - psi), 0.0), alpha); };
  const DVec3 direct =
      Att(abc1, kInf, d1) * (kKd * kLd * std::cos(phi1) + kKs * kLs * phong(phi1)) +
      Att(abc2, kInf, d2) * spot2 *
          (kKd * D(spot.diffuse) * std::cos(phi2) + kKs * D(spot.specular) * phong(phi2)) +
      (kKd * D(distant.diffuse) * std::cos(phi3) + kKs * D(distant.specular) * phong(phi3));

  const SurfacePoint sp = MakeSurface(psi, alpha, kKa, kKd, kKs, kKe);
  const std::vector<Light> lights = {point, spot, distant};
  {
    const LightSet set = prepareLights(lights, F(kScene), AmbientMode::Seed);
    const DVec3 want = kKe + kKa * (kScene + D(point.ambient) + D(spot.ambient) +
                                    D(distant.ambient)) +
                       direct;
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, "seed");
  }
  {
    const LightSet set = prepareLights(lights, F(kScene), AmbientMode::OpenGL);
    const DVec3 want = kKe + kKa * kScene + Att(abc1, kInf, d1) * kKa * D(point.ambient) +
                       Att(abc2, kInf, d2) * spot2 * kKa * D(spot.ambient) +
                       kKa * D(distant.ambient) + direct;
    ExpectColor(shadePoint(sp, set, ShadingSettings{}), want, kRel, "opengl");
  }
  // Each light alone, summed, equals all three together (Seed, no scene ambient).
  DVec3 sum(0.0);
  for (const Light& l : lights) {
    sum += D(shadePoint(sp, prepareLights({l}, Vec3(0.0f), AmbientMode::Seed), ShadingSettings{}) -
             sp.ke);
  }
  sum += D(sp.ke);
  ExpectColor(shadePoint(sp, prepareLights(lights, Vec3(0.0f), AmbientMode::Seed),
                         ShadingSettings{}),
              sum, kRel, "superposition");
}

// ---------------------------------------------------------------------------
// Toon

TEST(Toon, QuantizedDiffuseHasExactlyBandsLevels) {
  for (int bands : {2, 3, 4, 5, 8, 16}) {
    std::set<float> levels;
    float previous = -1.0f;
    const int n = 100000;
    for (int i = 0; i <= n; ++i) {
      const float x = float(i) / float(n);
      const float q = quantizeToonDiffuse(x, bands);
      levels.insert(q);
      EXPECT_GE(q, previous) << "monotonic, bands " << bands << " x " << x;
      EXPECT_GE(q, 0.0f);
      EXPECT_LE(q, 1.0f);
      previous = q;
    }
    EXPECT_EQ(levels.size(), size_t(bands)) << "bands " << bands;
    EXPECT_EQ(quantizeToonDiffuse(0.0f, bands), 0.0f) << "bands " << bands;
    EXPECT_EQ(quantizeToonDiffuse(1.0f, bands), 1.0f) << "bands " << bands;
  }
}

// (Toon.DefaultsAreFourBandsAndHalfThreshold, which restated the constants,
// is replaced by ReferenceFrames.DefaultSettingsAreTheDocumentedDefaults:
// a default RenderSettings renders as the documented defaults do.)

TEST(Toon, SpecularIsThresholdedAtHalf) {
  // Toon: S >= 0.5 gives full ks Ls (times f_att), else none; kd = 0.
  struct Row {
    double s;  // wanted Phong factor (r.v)^alpha
    double alpha;
    const char* note;
  };
  const Row rows[] = {
      {0.9, 4.0, "0.9: full"},    {0.6, 4.0, "0.6: full"},   {0.51, 2.0, "0.51: full"},
      {0.49, 2.0, "0.49: none"},  {0.3, 4.0, "0.3: none"},   {0.05, 8.0, "0.05: none"},
      {1.0, 1.0, "mirror: full"},
  };
  const double phi = Rad(40.0), d = 2.0;
  const DVec3 abc(1, 0.25, 0.125);
  for (const Row& row : rows) {
    const double psi = phi - std::acos(std::pow(row.s, 1.0 / row.alpha));  // cos(phi-psi)^a = s
    const Light light = PointLightAt(phi, d, abc);
    const LightSet set = prepareLights({light}, Vec3(0.0f), AmbientMode::Seed);
    const SurfacePoint sp = MakeSurface(psi, row.alpha, DVec3(0), DVec3(0), kKs, DVec3(0));
    const DVec3 want = Att(abc, kInf, d) * kKs * kLs * (row.s >= 0.5 ? 1.0 : 0.0);
    ExpectColor(shadePointToon(sp, set, ShadingSettings{}), want, kRel, row.note);
  }
  // Light below the surface: no toon specular even where r.v > 0.5.
  const Light below = PointLightAt(Rad(100.0), d, abc);
  const SurfacePoint sp = MakeSurface(Rad(80.0), 1.0, DVec3(0), DVec3(0), kKs, DVec3(0));
  ExpectColor(shadePointToon(sp, prepareLights({below}, Vec3(0.0f), AmbientMode::Seed),
                             ShadingSettings{}),
              DVec3(0.0), kRel, "below");
}

TEST(Toon, DiffuseIsOneOfTheBandLevels) {
  // The diffuse factor max(l.n, 0) is quantized to `bands` levels; head-on is full.
  const double d = 1.5;
  const DVec3 abc(1, 0.5, 0);
  for (int bands : {2, 4, 5}) {
    ShadingSettings settings;
    settings.toon.bands = bands;
    for (double phi_deg : {0.0, 20.0, 40.0, 55.0, 70.0, 85.0}) {
      const double phi = Rad(phi_deg);
      const LightSet set =
          prepareLights({PointLightAt(phi, d, abc)}, Vec3(0.0f), AmbientMode::Seed);
      const SurfacePoint sp = MakeSurface(0.0, 1.0, DVec3(0), DVec3(1.0), DVec3(0), DVec3(0));
      const Vec3 got = shadePointToon(sp, set, settings);
      const double level = got.x / (Att(abc, kInf, d) * kLd.x);
      const double step = 1.0 / (bands - 1);
      const double nearest = std::round(level / step) * step;
      EXPECT_NEAR(level, nearest, 1e-5) << "bands " << bands << " phi " << phi_deg;
      EXPECT_LE(std::abs(level - std::cos(phi)), step + 1e-6) << "within one band";
      if (phi_deg == 0.0) {
        EXPECT_NEAR(level, 1.0, 1e-5);
      }
      ExpectRel(got.y, level * Att(abc, kInf, d) * kLd.y, kRel, "same level in g");
    }
  }
}

// ---------------------------------------------------------------------------
// Vectors

const DVec3 kNormals[] = {
    DVec3(0, 0, 1), DVec3(0, 1, 0), glm::normalize(DVec3(1, 2, 3)),
    glm::normalize(DVec3(-0.3, 0.8, -0.5)),
};

// Unit vector at `theta` from unit n, rotated `az` about n.
DVec3 AtAngle(const DVec3& n, double theta, double az) {
  const DVec3 helper = std::abs(n.x) < 0.9 ? DVec3(1, 0, 0) : DVec3(0, 1, 0);
  const DVec3 t = glm::normalize(glm::cross(n, helper));
  const DVec3 b = glm::cross(n, t);
  return std::cos(theta) * n + std::sin(theta) * (std::cos(az) * t + std::sin(az) * b);
}

TEST(Vectors, ReflectMirrorsAboutNormal) {
  for (const DVec3& n : kNormals) {
    for (double theta_deg : {0.0, 15.0, 45.0, 70.0, 89.0, 120.0}) {
      for (double az : {0.0, 1.0, 2.5}) {
        const DVec3 l = AtAngle(n, Rad(theta_deg), az);
        const Vec3 r = reflect(F(l), F(n));
        const DVec3 want = 2.0 * glm::dot(l, n) * n - l;  // r = 2(l.n)n - l
        const std::string what = "theta " + std::to_string(theta_deg);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], want[i], 1e-6) << what;
        EXPECT_NEAR(glm::dot(D(r), n), glm::dot(l, n), 1e-6) << what << " angle in = out";
        EXPECT_NEAR(glm::length(D(r)), 1.0, 1e-6) << what << " unit";
        EXPECT_NEAR(glm::dot(D(r), glm::cross(l, n)), 0.0, 1e-6) << what << " coplanar";
      }
    }
  }
}

TEST(Vectors, HalfwayIsNormalizedSum) {
  for (const DVec3& n : kNormals) {
    for (double a : {0.0, 20.0, 60.0}) {
      for (double b : {0.0, 35.0, 80.0}) {
        const DVec3 l = AtAngle(n, Rad(a), 0.3), v = AtAngle(n, Rad(b), 2.0);
        const std::optional<Vec3> h = halfway(F(l), F(v));
        ASSERT_TRUE(h.has_value());
        const DVec3 want = (l + v) / glm::length(l + v);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR((*h)[i], want[i], 1e-6);
        EXPECT_NEAR(glm::dot(D(*h), l), glm::dot(D(*h), v), 1e-6) << "bisects";
      }
    }
  }
  EXPECT_FALSE(halfway(Vec3(0, 0, 1), Vec3(0, 0, -1)).has_value()) << "l = -v";
}

TEST(Vectors, RefractObeysSnellsLaw) {
  struct Row {
    double eta1, eta2, theta_deg;
  };
  const Row rows[] = {
      {1.0, 1.5, 0.0},  {1.0, 1.5, 30.0}, {1.0, 1.5, 60.0}, {1.0, 1.5, 89.0},
      {1.0, 1.33, 45.0}, {1.5, 1.0, 20.0}, {1.5, 1.0, 40.0}, {1.33, 1.0, 48.0},
      {1.2, 1.2, 50.0},  {2.4, 1.0, 24.0},
  };
  for (const DVec3& n : kNormals) {
    for (const Row& row : rows) {
      const double th1 = Rad(row.theta_deg), eta = row.eta1 / row.eta2;
      const DVec3 l = AtAngle(n, th1, 0.7);
      const std::optional<Vec3> t = refract(F(l), F(n), float(eta));
      const std::string what = std::to_string(row.eta1) + "->" + std::to_string(row.eta2) +
                               " at " + std::to_string(row.theta_deg);
      ASSERT_TRUE(t.has_value()) << what;
      const DVec3 td = D(*t);
      EXPECT_NEAR(glm::length(td), 1.0, 1e-5) << what << " unit";
      EXPECT_LT(glm::dot(td, n), 0.0) << what << " transmitted to the other side";
      // eta1 sin(theta1) = eta2 sin(theta2), theta2 measured from -n.
      const double sin2 = glm::length(glm::cross(td, n));
      EXPECT_NEAR(row.eta1 * std::sin(th1), row.eta2 * sin2, 1e-5) << what << " Snell";
      EXPECT_NEAR(glm::dot(td, glm::cross(l, n)), 0.0, 1e-5) << what << " coplanar";
      // Tangential part opposite to l's: t bends through the surface.
      const DVec3 lt = l - glm::dot(l, n) * n, tt = td - glm::dot(td, n) * n;
      if (row.theta_deg > 0.0) {
        EXPECT_LT(glm::dot(lt, tt), 0.0) << what;
      }
      // Closed form: t = -eta l + (eta cos1 - sqrt(1 - eta^2 (1 - cos1^2))) n.
      const double c1 = std::cos(th1);
      const DVec3 want = -eta * l + (eta * c1 - std::sqrt(1 - eta * eta * (1 - c1 * c1))) * n;
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(td[i], want[i], 1e-5) << what;
    }
  }
}

TEST(Vectors, RefractTotalInternalReflectionPastCriticalAngle) {
  // Radicand 1 - eta^2 sin^2 theta < 0 past theta_c = asin(eta2/eta1).
  struct Row {
    double eta1, eta2;
  };
  for (const Row& row : {Row{1.5, 1.0}, Row{1.33, 1.0}, Row{2.4, 1.0}, Row{1.5, 1.33}}) {
    const double crit = std::asin(row.eta2 / row.eta1), eta = row.eta1 / row.eta2;
    const DVec3 n(0, 0, 1);
    for (double delta : {1e-3, 1e-2, 0.2}) {
      const std::string what = std::to_string(row.eta1) + "->" + std::to_string(row.eta2) +
                               " delta " + std::to_string(delta);
      const std::optional<Vec3> below = refract(F(Dir(crit - delta)), F(n), float(eta));
      ASSERT_TRUE(below.has_value()) << what << " below the critical angle";
      const double sin2 = glm::length(glm::cross(D(*below), n));
      EXPECT_NEAR(row.eta1 * std::sin(crit - delta), row.eta2 * sin2, 1e-4) << what;
      EXPECT_FALSE(refract(F(Dir(crit + delta)), F(n), float(eta)).has_value())
          << what << " past the critical angle";
    }
    EXPECT_FALSE(refract(F(Dir(Rad(89.0))), F(n), float(eta)).has_value()) << "grazing";
  }
}

TEST(Vectors, PlaneNormalIsCrossOfEdgesCounterClockwise) {
  struct Row {
    DVec3 p1, p2, p3;
  };
  const Row rows[] = {
      {DVec3(0, 0, 0), DVec3(1, 0, 0), DVec3(0, 1, 0)},    // CCW seen from +z: +z
      {DVec3(1, 1, 5), DVec3(3, 1, 5), DVec3(1, 4, 5)},    // +z, |n| = 2 * area = 6
      {DVec3(0, 0, 0), DVec3(0, 1, 0), DVec3(1, 0, 0)},    // clockwise: -z
      {DVec3(1, 2, 3), DVec3(-2, 0.5, 4), DVec3(0, -1, 2)},  // general
      {DVec3(0, 0, 0), DVec3(0, 0, 2), DVec3(0, 3, 0)},    // CCW seen from -x: -x
  };
  for (const Row& row : rows) {
    const Vec3 got = planeNormal(F(row.p1), F(row.p2), F(row.p3));
    const DVec3 want = glm::cross(row.p2 - row.p1, row.p3 - row.p1);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 1e-5 * (1 + std::abs(want[i])));
    // Cyclic order keeps the orientation; swapping two points reverses it.
    const Vec3 cyc = planeNormal(F(row.p2), F(row.p3), F(row.p1));
    const Vec3 rev = planeNormal(F(row.p1), F(row.p3), F(row.p2));
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(cyc[i], want[i], 1e-5 * (1 + std::abs(want[i])));
      EXPECT_NEAR(rev[i], -want[i], 1e-5 * (1 + std::abs(want[i])));
    }
  }
  EXPECT_GT(planeNormal(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)).z, 0.0f);
  EXPECT_NEAR(planeNormal(Vec3(1, 1, 5), Vec3(3, 1, 5), Vec3(1, 4, 5)).z, 6.0f, 1e-5f);
}

TEST(Vectors, ParametricSphereNormalIsRadial) {
  // n = dp/du x dp/dv of c + r notesSphere(u, v) is parallel to (p - c)/r.
  struct Sphere {
    DVec3 c;
    double r;
  };
  for (const Sphere& s : {Sphere{DVec3(0), 1.0}, Sphere{DVec3(1, -2, 3), 2.5}}) {
    auto surface = [&](float u, float v) { return F(s.c) + float(s.r) * notesSphere(u, v); };
    for (float u : {-1.2f, -0.5f, 0.0f, 0.3f, 1.0f, 1.4f}) {
      for (float v : {0.0f, 0.7f, 2.0f, -2.5f, 4.0f}) {
        // notesSphere written out: (cos u sin v, cos u cos v, sin u).
        const DVec3 radial(std::cos(u) * std::sin(v), std::cos(u) * std::cos(v), std::sin(u));
        const DVec3 p = D(surface(u, v));
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], s.c[i] + s.r * radial[i], 1e-5);
        const DVec3 n = D(parametricNormal(surface, u, v));
        ASSERT_GT(glm::length(n), 0.0);
        EXPECT_NEAR(std::abs(glm::dot(glm::normalize(n), (p - s.c) / s.r)), 1.0, 1e-4)
            << "u " << u << " v " << v;
      }
    }
  }
}

TEST(Vectors, ImplicitSphereNormalIsRadial) {
  // grad(|p - c|^2 - r^2) = 2 (p - c): parallel to (p - c)/r, length 2r.
  struct Sphere {
    DVec3 c;
    double r;
  };
  for (const Sphere& s : {Sphere{DVec3(0), 1.0}, Sphere{DVec3(1, 2, 3), 2.0},
                          Sphere{DVec3(-0.5, 0.25, 4), 0.75}}) {
    const Vec3 c = F(s.c);
    const float r = float(s.r);
    auto f = [&](const Vec3& p) { return glm::dot(p - c, p - c) - r * r; };
    for (const DVec3& dir : {DVec3(1, 0, 0), DVec3(0, -1, 0), DVec3(0, 0, 1),
                             glm::normalize(DVec3(1, 1, 1)), glm::normalize(DVec3(-2, 0.5, 3))}) {
      const DVec3 p = s.c + s.r * dir;
      const DVec3 g = D(implicitNormal(f, F(p)));
      EXPECT_NEAR(std::abs(glm::dot(glm::normalize(g), (p - s.c) / s.r)), 1.0, 1e-4);
      EXPECT_NEAR(glm::length(g), 2.0 * s.r, 1e-3 * 2.0 * s.r);
      EXPECT_GT(glm::dot(g, dir), 0.0) << "outward";
    }
  }
}

}  // namespace
}  // namespace tessera

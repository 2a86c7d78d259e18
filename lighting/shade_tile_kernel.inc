// The lighting kernel, once for every instruction set: each of
// shade_tile_{scalar,avx2,avx512}.cpp defines TESSERA_KERNEL_NS and V, then
// includes this file. See lighting/shade_tile.h for what it computes.
//
// Loop order: pixels outer (one vector of V::kWidth pixels, its G-buffer
// values held in registers), lights inner (each light's fields broadcast).
// Per-light branches (type, range, exponent) are on scalars, so they are
// perfectly predicted; only per-pixel choices are masked.
//
// Flops of one light-pixel evaluation of a point light with a range and
// Phong specular, counting an FMA as two: L = q - p 3, d^2 5, rsqrt + Newton
// 5, d 1, l 3, attenuation 4 + rcp 4, range window 5, l.n 5, l.v 5, r.v 3,
// clamps 2, pow 47 (log2 30, multiply 1, exp2 16), weights 3, three sums of
// D and S 12: about 107.

namespace tessera::TESSERA_KERNEL_NS {
namespace {

#include "lighting/fast_pow.h"

template <bool kBlinn, bool kGlAmbient>
void shadeTileImpl(const TileShadingInput& in, const LightSoAView& L, const uint32_t* lights,
                   size_t light_count, TileShadingOutput& out) {
  using F = typename V::F;
  const F zero = V::set1(0.0f), one = V::set1(1.0f), two = V::set1(2.0f);
  for (int i = 0; i < in.count; i += V::kWidth) {
    const F px = V::load(in.px + i), py = V::load(in.py + i), pz = V::load(in.pz + i);
    const F nx = V::load(in.nx + i), ny = V::load(in.ny + i), nz = V::load(in.nz + i);
    const F vx = V::load(in.vx + i), vy = V::load(in.vy + i), vz = V::load(in.vz + i);
    const F alpha = V::load(in.alpha + i);
    const F n_dot_v = V::fma(nx, vx, V::fma(ny, vy, nz * vz));
    F dr = zero, dg = zero, db = zero, sr = zero, sg = zero, sb = zero;
    F ar = zero, ag = zero, ab = zero;

    for (size_t k = 0; k < light_count; ++k) {
      const uint32_t j = lights[k];
      F lx, ly, lz, weight;
      if (L.kind[j] == LightSoA::kDistant) {
        lx = V::set1(-L.sx[j]);
        ly = V::set1(-L.sy[j]);
        lz = V::set1(-L.sz[j]);
        weight = one;
      } else {
        const F tx = V::set1(L.px[j]) - px, ty = V::set1(L.py[j]) - py,
                tz = V::set1(L.pz[j]) - pz;
        const F d2 = V::max(V::fma(tx, tx, V::fma(ty, ty, tz * tz)), V::set1(1e-30f));
        const auto reached = V::lt(d2, V::set1(L.radius2[j]));
        if (!V::any(reached)) continue;
        const F inv_d = V::rsqrt(d2);
        const F d = d2 * inv_d;
        lx = tx * inv_d;
        ly = ty * inv_d;
        lz = tz * inv_d;
        weight = V::rcp(V::fma(V::fma(V::set1(L.att_c[j]), d, V::set1(L.att_b[j])), d,
                               V::set1(L.att_a[j])));
        if (L.inv_range2[j] > 0.0f) {  // the range window
          const F q2 = d2 * V::set1(L.inv_range2[j]);
          const F w = V::max(one - q2 * q2, zero);
          weight = weight * w * w;
        }
        if (L.kind[j] == LightSoA::kSpot) {
          const F cos_t = -V::fma(lx, V::set1(L.sx[j]), V::fma(ly, V::set1(L.sy[j]),
                                                               lz * V::set1(L.sz[j])));
          F cone;
          if (L.hard_edged[j]) {
            cone = V::select(V::lt(cos_t, V::set1(L.cos_outer[j])), zero, one);
          } else {
            const F t = V::min(V::max((cos_t - V::set1(L.cos_outer[j])) * V::set1(L.inv_cone[j]),
                                      zero), one);
            cone = t * t;
          }
          if (L.exponent[j] != 0.0f) {
            cone = cone * fastPow<V>(V::max(cos_t, zero), V::set1(L.exponent[j]));
          }
          weight = weight * cone;
        }
        weight = V::select(reached, weight, zero);
      }
      const F l_dot_n = V::fma(lx, nx, V::fma(ly, ny, lz * nz));
      if constexpr (kGlAmbient) {
        ar = V::fma(weight, V::set1(L.la_r[j]), ar);
        ag = V::fma(weight, V::set1(L.la_g[j]), ag);
        ab = V::fma(weight, V::set1(L.la_b[j]), ab);
      }
      const auto lit = V::gt(l_dot_n, zero);
      if (!V::any(lit)) continue;
      const F wd = weight * V::max(l_dot_n, zero);
      dr = V::fma(wd, V::set1(L.ld_r[j]), dr);
      dg = V::fma(wd, V::set1(L.ld_g[j]), dg);
      db = V::fma(wd, V::set1(L.ld_b[j]), db);

      const F l_dot_v = V::fma(lx, vx, V::fma(ly, vy, lz * vz));
      F base;
      if constexpr (kBlinn) {
        // n.h with h = (l + v)/|l + v| and |l + v|^2 = 2 + 2 l.v for unit l, v.
        const F len2 = V::fma(two, l_dot_v, two);
        base = (l_dot_n + n_dot_v) * V::rsqrt(V::max(len2, V::set1(1e-30f)));
        base = V::select(V::gt(len2, zero), base, zero);
      } else {
        base = V::fma(two * l_dot_n, n_dot_v, -l_dot_v);  // r.v, r = 2(l.n)n - l
      }
      const F spec = V::select(lit, fastPow<V>(V::min(V::max(base, zero), one), alpha), zero);
      const F ws = weight * spec;
      sr = V::fma(ws, V::set1(L.ls_r[j]), sr);
      sg = V::fma(ws, V::set1(L.ls_g[j]), sg);
      sb = V::fma(ws, V::set1(L.ls_b[j]), sb);
    }
    V::store(out.d_r + i, dr);
    V::store(out.d_g + i, dg);
    V::store(out.d_b + i, db);
    V::store(out.s_r + i, sr);
    V::store(out.s_g + i, sg);
    V::store(out.s_b + i, sb);
    V::store(out.a_r + i, ar);
    V::store(out.a_g + i, ag);
    V::store(out.a_b + i, ab);
  }
}

}  // namespace

void shadeTile(const KernelOptions& options, const TileShadingInput& in, const LightSoAView& L,
               const uint32_t* lights, size_t light_count, TileShadingOutput& out) {
  const bool blinn = options.specular == SpecularModel::BlinnPhong;
  if (blinn && options.gl_ambient) {
    shadeTileImpl<true, true>(in, L, lights, light_count, out);
  } else if (blinn) {
    shadeTileImpl<true, false>(in, L, lights, light_count, out);
  } else if (options.gl_ambient) {
    shadeTileImpl<false, true>(in, L, lights, light_count, out);
  } else {
    shadeTileImpl<false, false>(in, L, lights, light_count, out);
  }
}

}  // namespace tessera::TESSERA_KERNEL_NS

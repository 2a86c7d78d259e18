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
// D and S 12: about 107. (n.v is per pixel: computed once per block of
// pixels, not per light, and not counted.)

namespace tessera::TESSERA_KERNEL_NS {
namespace {

#include "lighting/fast_pow.h"

// U vectors of pixels are shaded together: their dependency chains (the
// pow is ~45 dependent operations) are independent, so the core overlaps
// them. U = 1 ran latency-bound at about one instruction per cycle.
//
// kToon: the toon variant's factors (shadePointToon, lighting/shade_point.h):
// the diffuse factor l.n in (0, 1) quantized to floor(l.n bands) / (bands - 1)
// (one band: 1 wherever lit), and the specular factor 1 where it reaches the
// threshold, else 0.
template <bool kBlinn, bool kGlAmbient, bool kToon>
void shadeTileImpl(const KernelOptions& options, const TileShadingInput& in,
                   const LightSoAView& L, const uint32_t* lights, size_t light_count,
                   TileShadingOutput& out) {
  using F = typename V::F;
  using M = typename V::M;
  constexpr int U = V::kWidth == 1 ? 4 : 2;
  const F zero = V::set1(0.0f), one = V::set1(1.0f), two = V::set1(2.0f);
  const int bands = options.toon_bands;
  const F toon_bands = V::set1(float(bands));
  const F toon_top = V::set1(float(bands - 1));
  const F toon_step = V::set1(bands > 1 ? 1.0f / float(bands - 1) : 1.0f);
  const F toon_threshold = V::set1(options.toon_specular_threshold);
  // A threshold at or below 0 lights the specular even where l.n <= 0.
  const bool toon_unlit_specular = kToon && !(options.toon_specular_threshold > 0.0f);
  for (int i0 = 0; i0 < in.count; i0 += U * V::kWidth) {
    F dr[U], dg[U], db[U], sr[U], sg[U], sb[U], ar[U], ag[U], ab[U];
    for (int u = 0; u < U; ++u) {
      dr[u] = dg[u] = db[u] = sr[u] = sg[u] = sb[u] = ar[u] = ag[u] = ab[u] = zero;
    }
    const TileShadingInput* pin = &in;
    // n.v depends on the pixel only: once per block, not once per light.
    alignas(64) float n_dot_v_block[U * V::kWidth];
    for (int u = 0; u < U; ++u) {
      const int i = i0 + u * V::kWidth;
      const F nv = V::fma(V::load(in.nx + i), V::load(in.vx + i),
                          V::fma(V::load(in.ny + i), V::load(in.vy + i),
                                 V::load(in.nz + i) * V::load(in.vz + i)));
      V::store(n_dot_v_block + u * V::kWidth, nv);
    }
    const float* pnv = n_dot_v_block;

    for (size_t k = 0; k < light_count; ++k) {
      // The pixels' inputs are re-read from L1 for every light rather than
      // held in registers: held, U = 2 blocks need more than 32 vector
      // registers and GCC spilled far more than these loads cost. The empty
      // asm stops the loads from being hoisted out of the loop.
      asm("" : "+r"(pin), "+r"(pnv));
      F px[U], py[U], pz[U], nx[U], ny[U], nz[U], vx[U], vy[U], vz[U], alpha[U], n_dot_v[U];
      for (int u = 0; u < U; ++u) {
        const int i = i0 + u * V::kWidth;
        px[u] = V::load(pin->px + i), py[u] = V::load(pin->py + i), pz[u] = V::load(pin->pz + i);
        nx[u] = V::load(pin->nx + i), ny[u] = V::load(pin->ny + i), nz[u] = V::load(pin->nz + i);
        vx[u] = V::load(pin->vx + i), vy[u] = V::load(pin->vy + i), vz[u] = V::load(pin->vz + i);
        alpha[u] = V::load(pin->alpha + i);
        n_dot_v[u] = V::load(pnv + u * V::kWidth);
      }
      const float* Lj = L.packed + size_t(lights[k]) * LightSoA::kPackedFloats;
      F lx[U], ly[U], lz[U], weight[U];
      if (Lj[LightSoA::kKind] == float(LightSoA::kDistant)) {
        for (int u = 0; u < U; ++u) {
          lx[u] = V::set1(-Lj[LightSoA::kSx]);
          ly[u] = V::set1(-Lj[LightSoA::kSy]);
          lz[u] = V::set1(-Lj[LightSoA::kSz]);
          weight[u] = one;
        }
      } else {
        const F qx = V::set1(Lj[LightSoA::kPx]), qy = V::set1(Lj[LightSoA::kPy]), qz = V::set1(Lj[LightSoA::kPz]);
        const F radius2 = V::set1(Lj[LightSoA::kRadius2]);
        F d2[U];
        M reached[U];
        bool any_reached = false;
        for (int u = 0; u < U; ++u) {
          lx[u] = qx - px[u];
          ly[u] = qy - py[u];
          lz[u] = qz - pz[u];
          d2[u] = V::max(V::fma(lx[u], lx[u], V::fma(ly[u], ly[u], lz[u] * lz[u])), V::set1(1e-30f));
          reached[u] = V::lt(d2[u], radius2);
          any_reached = any_reached || V::any(reached[u]);
        }
        if (!any_reached) continue;
        const F a = V::set1(Lj[LightSoA::kAttA]), b = V::set1(Lj[LightSoA::kAttB]), c = V::set1(Lj[LightSoA::kAttC]);
        for (int u = 0; u < U; ++u) {
          const F inv_d = V::rsqrt(d2[u]);
          const F d = d2[u] * inv_d;
          lx[u] = lx[u] * inv_d;
          ly[u] = ly[u] * inv_d;
          lz[u] = lz[u] * inv_d;
          weight[u] = V::rcp(V::fma(V::fma(c, d, b), d, a));
        }
        if (Lj[LightSoA::kInvRange2] > 0.0f) {  // the range window
          const F inv_r2 = V::set1(Lj[LightSoA::kInvRange2]);
          for (int u = 0; u < U; ++u) {
            const F q2 = d2[u] * inv_r2;
            const F w = V::max(one - q2 * q2, zero);
            weight[u] = weight[u] * w * w;
          }
        }
        if (Lj[LightSoA::kKind] == float(LightSoA::kSpot)) {
          const F sx = V::set1(Lj[LightSoA::kSx]), sy = V::set1(Lj[LightSoA::kSy]), sz = V::set1(Lj[LightSoA::kSz]);
          const F cos_o = V::set1(Lj[LightSoA::kCosOuter]), inv_cone = V::set1(Lj[LightSoA::kInvCone]);
          for (int u = 0; u < U; ++u) {
            const F cos_t = -V::fma(lx[u], sx, V::fma(ly[u], sy, lz[u] * sz));
            F cone;
            if (Lj[LightSoA::kHardEdged] != 0.0f) {
              cone = V::select(V::lt(cos_t, cos_o), zero, one);
            } else {
              const F t = V::min(V::max((cos_t - cos_o) * inv_cone, zero), one);
              cone = t * t;
            }
            if (Lj[LightSoA::kExponent] != 0.0f) {
              cone = cone * fastPow<V>(V::max(cos_t, zero), V::set1(Lj[LightSoA::kExponent]));
            }
            weight[u] = weight[u] * cone;
          }
        }
        for (int u = 0; u < U; ++u) weight[u] = V::select(reached[u], weight[u], zero);
      }
      F l_dot_n[U];
      M lit[U];
      bool any_lit = false;
      for (int u = 0; u < U; ++u) {
        l_dot_n[u] = V::fma(lx[u], nx[u], V::fma(ly[u], ny[u], lz[u] * nz[u]));
        if constexpr (kGlAmbient) {
          ar[u] = V::fma(weight[u], V::set1(Lj[LightSoA::kLaR]), ar[u]);
          ag[u] = V::fma(weight[u], V::set1(Lj[LightSoA::kLaG]), ag[u]);
          ab[u] = V::fma(weight[u], V::set1(Lj[LightSoA::kLaB]), ab[u]);
        }
        lit[u] = V::gt(l_dot_n[u], zero);
        any_lit = any_lit || V::any(lit[u]);
      }
      if (!any_lit && !toon_unlit_specular) continue;
      const F ld_r = V::set1(Lj[LightSoA::kLdR]), ld_g = V::set1(Lj[LightSoA::kLdG]), ld_b = V::set1(Lj[LightSoA::kLdB]);
      const F ls_r = V::set1(Lj[LightSoA::kLsR]), ls_g = V::set1(Lj[LightSoA::kLsG]), ls_b = V::set1(Lj[LightSoA::kLsB]);
      for (int u = 0; u < U; ++u) {
        F diffuse = V::max(l_dot_n[u], zero);
        if constexpr (kToon) {
          if (bands <= 1) {
            diffuse = V::select(lit[u], one, zero);
          } else {
            const F level = V::min(V::floor(l_dot_n[u] * toon_bands), toon_top);
            diffuse = V::select(lit[u], V::min(level * toon_step, one), zero);
            diffuse = V::select(V::le(one, l_dot_n[u]), one, diffuse);
          }
        }
        const F wd = weight[u] * diffuse;
        dr[u] = V::fma(wd, ld_r, dr[u]);
        dg[u] = V::fma(wd, ld_g, dg[u]);
        db[u] = V::fma(wd, ld_b, db[u]);
        const F l_dot_v = V::fma(lx[u], vx[u], V::fma(ly[u], vy[u], lz[u] * vz[u]));
        F base;
        if constexpr (kBlinn) {
          // n.h with h = (l + v)/|l + v| and |l + v|^2 = 2 + 2 l.v for unit l, v.
          const F len2 = V::fma(two, l_dot_v, two);
          base = (l_dot_n[u] + n_dot_v[u]) * V::rsqrt(V::max(len2, V::set1(1e-30f)));
          base = V::select(V::gt(len2, zero), base, zero);
        } else {
          base = V::fma(two * l_dot_n[u], n_dot_v[u], -l_dot_v);  // r.v, r = 2(l.n)n - l
        }
        F spec = V::select(lit[u], fastPow<V>(V::min(V::max(base, zero), one), alpha[u]), zero);
        if constexpr (kToon) spec = V::select(V::le(toon_threshold, spec), one, zero);
        const F ws = weight[u] * spec;
        sr[u] = V::fma(ws, ls_r, sr[u]);
        sg[u] = V::fma(ws, ls_g, sg[u]);
        sb[u] = V::fma(ws, ls_b, sb[u]);
      }
    }
    for (int u = 0; u < U; ++u) {
      const int i = i0 + u * V::kWidth;
      V::store(out.d_r + i, dr[u]);
      V::store(out.d_g + i, dg[u]);
      V::store(out.d_b + i, db[u]);
      V::store(out.s_r + i, sr[u]);
      V::store(out.s_g + i, sg[u]);
      V::store(out.s_b + i, sb[u]);
      V::store(out.a_r + i, ar[u]);
      V::store(out.a_g + i, ag[u]);
      V::store(out.a_b + i, ab[u]);
    }
  }
}

}  // namespace

void shadeTile(const KernelOptions& options, const TileShadingInput& in, const LightSoAView& L,
               const uint32_t* lights, size_t light_count, TileShadingOutput& out) {
  const bool blinn = options.specular == SpecularModel::BlinnPhong;
  const auto run = [&](auto toon) {
    constexpr bool kToon = decltype(toon)::value;
    if (blinn && options.gl_ambient) {
      shadeTileImpl<true, true, kToon>(options, in, L, lights, light_count, out);
    } else if (blinn) {
      shadeTileImpl<true, false, kToon>(options, in, L, lights, light_count, out);
    } else if (options.gl_ambient) {
      shadeTileImpl<false, true, kToon>(options, in, L, lights, light_count, out);
    } else {
      shadeTileImpl<false, false, kToon>(options, in, L, lights, light_count, out);
    }
  };
  if (options.toon) {
    run(std::true_type{});
  } else {
    run(std::false_type{});
  }
}

void viewVectors(const float* eye, TileShadingInput& in) {
  using F = typename V::F;
  const F ex = V::set1(eye[0]), ey = V::set1(eye[1]), ez = V::set1(eye[2]);
  for (int i = 0; i < in.count; i += V::kWidth) {
    const F x = ex - V::load(in.px + i), y = ey - V::load(in.py + i), z = ez - V::load(in.pz + i);
    // The eye is never on a visible surface (it is in front of the near
    // plane); the floor only keeps inert padding lanes finite.
    const F inv = V::rsqrt(V::max(V::fma(x, x, V::fma(y, y, z * z)), V::set1(1e-30f)));
    V::store(in.vx + i, x * inv);
    V::store(in.vy + i, y * inv);
    V::store(in.vz + i, z * inv);
  }
}

void compose(const float* ambient, const TileMaterial& m, const TileShadingOutput& o, int count,
             TileColour& c) {
  using F = typename V::F;
  const F la_r = V::set1(ambient[0]), la_g = V::set1(ambient[1]), la_b = V::set1(ambient[2]);
  for (int i = 0; i < count; i += V::kWidth) {
    V::store(c.r + i, V::fma(V::load(m.ks_r + i), V::load(o.s_r + i),
                             V::fma(V::load(m.kd_r + i), V::load(o.d_r + i),
                                    V::fma(V::load(m.ka_r + i), la_r + V::load(o.a_r + i),
                                           V::load(m.ke_r + i)))));
    V::store(c.g + i, V::fma(V::load(m.ks_g + i), V::load(o.s_g + i),
                             V::fma(V::load(m.kd_g + i), V::load(o.d_g + i),
                                    V::fma(V::load(m.ka_g + i), la_g + V::load(o.a_g + i),
                                           V::load(m.ke_g + i)))));
    V::store(c.b + i, V::fma(V::load(m.ks_b + i), V::load(o.s_b + i),
                             V::fma(V::load(m.kd_b + i), V::load(o.d_b + i),
                                    V::fma(V::load(m.ka_b + i), la_b + V::load(o.a_b + i),
                                           V::load(m.ke_b + i)))));
  }
}

// Mask bits of a vector's first m lanes (m <= V::kWidth <= 16).
inline uint32_t firstLanes(int m) { return (1u << m) - 1u; }

// A whole vector to an image plane, which the pass does not read back: a
// streaming store (no read for ownership, no cache pollution) where p is
// aligned to the vector, an ordinary one elsewhere.
template <class W>
void storeOut(float* p, typename W::F v) {
#if defined(__AVX512F__)
  if constexpr (W::kWidth == 16) {
    if ((reinterpret_cast<uintptr_t>(p) & 63) == 0) return _mm512_stream_ps(p, v);
  }
#endif
#if defined(__AVX2__)
  if constexpr (W::kWidth == 8) {
    if ((reinterpret_cast<uintptr_t>(p) & 31) == 0) return _mm256_stream_ps(p, v);
  }
#endif
  W::storeMasked(p, firstLanes(W::kWidth), v);
}

// Where a vector's coefficients come from without per-pixel planes: its
// covered lanes' materials, and whether they are all one (then broadcast).
struct VectorMaterials {
  typename V::I offsets;  // material * kCoefficientFloats, per lane
  uint32_t in_table;      // the covered lanes whose material is in the table
  const float* uniform;   // the shared material's coefficients, or null
};
inline VectorMaterials vectorMaterials(const TilePlanes& planes, size_t p, uint32_t covered) {
  VectorMaterials m;
  const typename V::I ids = V::loadMaskedI(planes.material + p, covered);
  const uint32_t first = planes.material[p + size_t(__builtin_ctz(covered))];
  m.offsets = V::mulI(ids, V::set1I(kCoefficientFloats));
  m.in_table = covered & V::maskBits(V::ltU(ids, V::set1I(int32_t(planes.table_size))));
  const bool same = first < planes.table_size &&
                    (V::maskBits(V::eqI(ids, V::set1I(int32_t(first)))) & covered) == covered;
  m.uniform = same ? planes.table + size_t(first) * kCoefficientFloats : nullptr;
  return m;
}
// Coefficient k (SurfaceCoefficients' float order) of the covered lanes;
// zero in those whose material is outside the table (nothing is read there).
inline typename V::F tableCoefficient(const TilePlanes& planes, const VectorMaterials& m, int k) {
  return m.uniform ? V::set1(m.uniform[k]) : V::gatherMasked(planes.table + k, m.offsets, m.in_table);
}

int gatherSpan(const TilePlanes& planes, const SpanRect& rect, float alpha_scale,
               const float* eye, const float* view, TileShadingInput& in, TileVector* vectors,
               int* covered) {
  using F = typename V::F;
  using I = typename V::I;
  const F scale = V::set1(alpha_scale);
  const I background = V::set1I(int32_t(kNoPrimitive));
  float* const dst[6] = {in.px, in.py, in.pz, in.nx, in.ny, in.nz};
  const float* const src[6] = {planes.position[0], planes.position[1], planes.position[2],
                               planes.normal[0],   planes.normal[1],   planes.normal[2]};
  int count = 0, slot = 0, pixels = 0;
  for (int y = rect.y0; y < rect.y1; ++y) {
    const size_t row = size_t(y) * rect.stride;
    for (int x = rect.x0; x < rect.x1; x += V::kWidth) {
      const uint32_t lanes = firstLanes(rect.x1 - x < V::kWidth ? rect.x1 - x : V::kWidth);
      const size_t p = row + size_t(x);
      const uint32_t bits =
          lanes & ~V::maskBits(V::eqI(V::loadMaskedI(planes.visibility + p, lanes), background));
      vectors[count++] = TileVector{p, lanes, bits, slot};
      if (bits == 0) continue;  // nothing to shade
      for (int c = 0; c < 6; ++c) V::store(dst[c] + slot, V::loadMasked(src[c] + p, bits));
      const F shininess =
          planes.shininess ? V::loadMasked(planes.shininess + p, bits)
                           : V::maskZero(bits, tableCoefficient(planes, vectorMaterials(planes, p, bits),
                                                                12));
      V::store(in.alpha + slot, scale * shininess);
      slot += V::kWidth;
      pixels += __builtin_popcount(bits);
    }
  }
  const int padded = (slot + kTileBlock - 1) / kTileBlock * kTileBlock;
  for (int i = slot; i < padded; ++i) {  // inert lanes: finite values, results unused
    in.px[i] = in.py[i] = in.pz[i] = 0.0f;
    in.nx[i] = in.ny[i] = 0.0f;
    in.nz[i] = 1.0f;
    in.alpha[i] = 1.0f;
  }
  in.count = padded;
  if (eye != nullptr) {
    viewVectors(eye, in);
  } else {
    const F vx = V::set1(view[0]), vy = V::set1(view[1]), vz = V::set1(view[2]);
    for (int i = 0; i < padded; i += V::kWidth) {
      V::store(in.vx + i, vx);
      V::store(in.vy + i, vy);
      V::store(in.vz + i, vz);
    }
  }
  *covered = pixels;
  return count;
}

void composeSpan(const float* ambient, const TilePlanes& planes, const TileVector* vectors,
                 int vector_count, const TileShadingOutput& o, const SpanImage& image) {
  using F = typename V::F;
  const uint32_t full = firstLanes(V::kWidth);
  const F zero = V::set1(0.0f), one = V::set1(1.0f), count = V::set1(image.count_value);
  const F la[3] = {V::set1(ambient[0]), V::set1(ambient[1]), V::set1(ambient[2])};
  const float* const d[3] = {o.d_r, o.d_g, o.d_b};
  const float* const s[3] = {o.s_r, o.s_g, o.s_b};
  const float* const a[3] = {o.a_r, o.a_g, o.a_b};
  float* const out[4] = {image.r, image.g, image.b, image.a};
  for (int j = 0; j < vector_count; ++j) {
    const TileVector& v = vectors[j];
    const size_t p = v.image;
    F value[5] = {zero, zero, zero, one, count};
    if (v.covered != 0) {
      const bool per_pixel = planes.shininess != nullptr;
      VectorMaterials m{};
      if (!per_pixel) m = vectorMaterials(planes, p, v.covered);
      for (int ch = 0; ch < 3; ++ch) {  // compose()'s sum, channel by channel
        const int k = v.slot;
        F ka, kd, ks, ke;
        if (per_pixel) {
          ka = V::loadMasked(planes.ka[ch] + p, v.covered);
          kd = V::loadMasked(planes.kd[ch] + p, v.covered);
          ks = V::loadMasked(planes.ks[ch] + p, v.covered);
          ke = V::loadMasked(planes.ke[ch] + p, v.covered);
        } else {  // the lanes outside v.covered are not stored
          ka = tableCoefficient(planes, m, ch);
          kd = tableCoefficient(planes, m, 3 + ch);
          ks = tableCoefficient(planes, m, 6 + ch);
          ke = tableCoefficient(planes, m, 9 + ch);
        }
        value[ch] = V::fma(ks, V::load(s[ch] + k),
                           V::fma(kd, V::load(d[ch] + k), V::fma(ka, la[ch] + V::load(a[ch] + k), ke)));
      }
    }
    const int planes_out = image.count ? 5 : 4;
    // Planes [2, 4) need no zeros at the background (SpanImage::background_ba_zero).
    const auto needs_zeros = [&](int c) { return !(image.background_ba_zero && (c == 2 || c == 3)); };
    if (v.covered == full) {  // the common case: a whole covered vector
      for (int c = 0; c < planes_out; ++c) storeOut<V>((c < 4 ? out[c] : image.count) + p, value[c]);
    } else if (v.covered == 0 && v.lanes == full) {
      for (int c = 0; c < planes_out; ++c)
        if (needs_zeros(c)) storeOut<V>((c < 4 ? out[c] : image.count) + p, zero);
    } else {  // an edge: zeros in the span's lanes, then the covered ones
      for (int c = 0; c < planes_out; ++c) {
        float* const dst = (c < 4 ? out[c] : image.count) + p;
        if (needs_zeros(c)) V::storeMasked(dst, v.lanes, zero);
        if (v.covered != 0) V::storeMasked(dst, v.covered, value[c]);
      }
    }
  }
}

}  // namespace tessera::TESSERA_KERNEL_NS

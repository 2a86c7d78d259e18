// Screen bounds of light spheres, a batch of kRectBatch at a time, once for
// every instruction set: each of cull_kernels_{scalar,avx2,avx512}.cpp
// defines TESSERA_KERNEL_NS and V, then includes this file.
//
// Float arithmetic only, every operation written out in a fixed order and
// compiled without contraction into FMAs (lighting/CMakeLists.txt), with
// IEEE division and square root: every ISA gives the same bits, lane by
// lane, as the scalar build. The bound stays conservative through explicit
// margins:
//   - the radius grows by 1e-5 of itself plus 1e-6 of the sum of the view
//     transform's term magnitudes (|m x| + |m y| + |m z| + |m w| of each
//     row): five times the float rounding of the transform, which grows
//     with the world coordinates and the camera's distance from the origin,
//     not with the (maybe small) view coordinates it produces;
//   - each image-plane tangent t moves out by 1e-5 max|t|: its rounding is
//     under 11 ulp of max|t| (d^2 - r^2 is formed as (d - r)(d + r), exact
//     to 3 ulp; the numerators c d +- root err by at most 2 ulp of
//     |c d| + root, which is at most max|t| (d^2 - r^2));
//   - one pixel on each side absorbs the rest (pixel mapping, the scale's
//     rounding).
// A sphere reaching the eye plane, a NaN anywhere, or an infinite radius
// (distant lights) gives the whole image.

namespace tessera::TESSERA_KERNEL_NS {

namespace {
// floor(p / tile) of a pixel coordinate clamped to [0, last] (which also
// keeps the conversion in range): pixels < 2^16 and tiles <= 32, so the
// quotient's fraction is at most 1 - 1/32 and its rounding never reaches
// the next integer.
inline typename V::I tileOf(typename V::F p, typename V::F last, typename V::F tile) {
  return V::toInt(V::div(V::floor(V::min(V::max(p, V::set1(0.0f)), last)), tile));
}
}  // namespace

void lightRects(const RectCamera& cam, const LightSpheres& in, LightRects& out) {
  using F = typename V::F;
  const F zero = V::set1(0.0f), one = V::set1(1.0f), inf = V::set1(INFINITY);
  const F last_x = V::set1(cam.last_x), last_y = V::set1(cam.last_y);
  const F half_w = V::set1(0.5f * cam.width), half_h = V::set1(0.5f * cam.height);
  const F x_scale = V::set1(cam.x_scale), y_scale = V::set1(cam.y_scale);
  const F tile = V::set1(cam.tile);
  const auto row = [&](int r, F x, F y, F z) {
    return ((V::set1(cam.view[r][0]) * x + V::set1(cam.view[r][1]) * y) +
            V::set1(cam.view[r][2]) * z) + V::set1(cam.view[r][3]);
  };
  const auto magnitude = [&](int r, F x, F y, F z) {  // what row()'s rounding scales with
    return ((V::abs(V::set1(cam.view[r][0]) * x) + V::abs(V::set1(cam.view[r][1]) * y)) +
            V::abs(V::set1(cam.view[r][2]) * z)) + V::set1(std::fabs(cam.view[r][3]));
  };
  uint32_t visible = 0;
  for (int i = 0; i < kRectBatch; i += V::kWidth) {
    const F wx = V::load(in.x + i), wy = V::load(in.y + i), wz = V::load(in.z + i);
    const F radius = V::load(in.radius + i);
    const F vx = row(0, wx, wy, wz), vy = row(1, wx, wy, wz), vz = row(2, wx, wy, wz);
    const auto finite = V::lt(radius * radius, inf);  // false for inf and NaN
    const F terms = (magnitude(0, wx, wy, wz) + magnitude(1, wx, wy, wz)) + magnitude(2, wx, wy, wz);
    const F r = radius * V::set1(1.00001f) + V::set1(1e-6f) * terms;
    const F d = zero - vz;  // view depth of the centre
    F x0, x1, y0, y1;
    auto seen = V::lt(zero, one);  // all lanes
    if (cam.orthographic) {
      x0 = (vx - r) * x_scale + half_w - one;
      x1 = (vx + r) * x_scale + half_w + one;
      y0 = half_h - (vy + r) * y_scale - one;
      y1 = half_h - (vy - r) * y_scale + one;
    } else {
      seen = V::notM(V::le(d + r, zero));  // not wholly behind the eye (NaN: seen)
      const F den = (d - r) * (d + r);
      // Tangent lines x = t depth of the sphere's section: t = (c d +- r
      // sqrt(c^2 + d^2 - r^2)) / (d^2 - r^2), moved out by the margin.
      const auto tangents = [&](F c, F& t0, F& t1) {
        const F root = r * V::sqrt(V::max(c * c + den, zero));
        const F cd = c * d;
        t0 = V::div(cd - root, den);
        t1 = V::div(cd + root, den);
        const F margin = V::set1(1e-5f) * V::max(V::abs(t0), V::abs(t1));
        t0 = t0 - margin;
        t1 = t1 + margin;
      };
      F tx0, tx1, ty0, ty1;
      tangents(vx, tx0, tx1);
      tangents(vy, ty0, ty1);
      x0 = tx0 * x_scale + half_w - one;
      x1 = tx1 * x_scale + half_w + one;
      y0 = half_h - ty1 * y_scale - one;
      y1 = half_h - ty0 * y_scale + one;
      // Reaching the eye plane: anywhere.
      const auto near = V::le(d - r, V::set1(1e-6f) * V::max(r, one));
      x0 = V::select(near, zero, x0);
      y0 = V::select(near, zero, y0);
      x1 = V::select(near, last_x, x1);
      y1 = V::select(near, last_y, y1);
    }
    // Distant lights and NaN bounds: anywhere (conservative).
    const auto anywhere = V::orM(V::notM(finite), V::notM(V::andM(V::le(x0, x1), V::le(y0, y1))));
    x0 = V::select(anywhere, zero, x0);
    y0 = V::select(anywhere, zero, y0);
    x1 = V::select(anywhere, last_x, x1);
    y1 = V::select(anywhere, last_y, y1);
    seen = V::orM(seen, V::notM(finite));
    const auto in_image = V::andM(V::andM(V::le(zero, x1), V::le(zero, y1)),
                                  V::andM(V::le(x0, last_x), V::le(y0, last_y)));
    visible |= V::maskBits(V::andM(seen, in_image)) << i;
    V::storeI(reinterpret_cast<uint32_t*>(out.tx0 + i), tileOf(x0, last_x, tile));
    V::storeI(reinterpret_cast<uint32_t*>(out.ty0 + i), tileOf(y0, last_y, tile));
    V::storeI(reinterpret_cast<uint32_t*>(out.tx1 + i), tileOf(x1, last_x, tile));
    V::storeI(reinterpret_cast<uint32_t*>(out.ty1 + i), tileOf(y1, last_y, tile));
    V::store(out.lo + i, V::select(finite, d - r, V::set1(-INFINITY)));
    V::store(out.hi + i, V::select(finite, d + r, inf));
  }
  out.visible = visible;
}

}  // namespace tessera::TESSERA_KERNEL_NS

// exp2, log2 and pow for the SIMD lighting kernel, over a core/simd.h
// vocabulary V. Polynomials after Cephes (S. Moshier): log on a mantissa
// reduced to [sqrt(1/2), sqrt(2)), exp2 on [-1/2, 1/2]. Tested bounds
// (tests/test_shade_tile.cpp): log2 within 3e-7 absolute plus the float
// rounding of its result, exp2 within 3e-7 relative, and pow(x, a) within
// 1e-5 relative wherever x^a > 1e-3, for exponents up to 8192.
//
// Included by each kernel translation unit inside its own namespace.

template <class V>
inline typename V::F fastLog2(typename V::F x) {
  using F = typename V::F;
  using I = typename V::I;
  // x = m 2^e with m in [sqrt(1/2), sqrt(2)).
  const I bits = V::bitsOf(x);
  I e = V::subI(V::srl23(bits), V::set1I(127));
  F m = V::fromBits(V::orI(V::andI(bits, V::set1I(0x007FFFFF)), V::set1I(0x3F800000)));
  const auto big = V::gt(m, V::set1(1.41421356f));
  m = V::select(big, m * V::set1(0.5f), m);
  F ef = V::toFloat(e);
  ef = V::select(big, ef + V::set1(1.0f), ef);
  const F z = m - V::set1(1.0f);
  const F z2 = z * z;
  F p = V::set1(7.0376836292e-2f);
  p = V::fma(p, z, V::set1(-1.1514610310e-1f));
  p = V::fma(p, z, V::set1(1.1676998740e-1f));
  p = V::fma(p, z, V::set1(-1.2420140846e-1f));
  p = V::fma(p, z, V::set1(1.4249322787e-1f));
  p = V::fma(p, z, V::set1(-1.6668057665e-1f));
  p = V::fma(p, z, V::set1(2.0000714765e-1f));
  p = V::fma(p, z, V::set1(-2.4999993993e-1f));
  p = V::fma(p, z, V::set1(3.3333331174e-1f));
  F ln = p * z * z2;
  ln = V::fma(V::set1(-0.5f), z2, ln);
  ln = ln + z;
  return V::fma(ln, V::set1(1.44269504089f), ef);
}

template <class V>
inline typename V::F fastExp2(typename V::F x) {
  using F = typename V::F;
  x = V::min(V::max(x, V::set1(-126.0f)), V::set1(127.0f));
  const F n = V::floor(x + V::set1(0.5f));
  const F f = x - n;  // [-1/2, 1/2]
  F p = V::set1(1.535336188319500e-4f);
  p = V::fma(p, f, V::set1(1.339887440266574e-3f));
  p = V::fma(p, f, V::set1(9.618437357674640e-3f));
  p = V::fma(p, f, V::set1(5.550332471162809e-2f));
  p = V::fma(p, f, V::set1(2.402264791363012e-1f));
  p = V::fma(p, f, V::set1(6.931472028550421e-1f));
  p = V::fma(p, f, V::set1(1.0f));
  const auto scale = V::fromBits(V::sll23(V::addI(V::toInt(n), V::set1I(127))));
  return p * scale;
}

// x^a for x >= 0, a >= 0, with 0^0 = 1 (a * log2(0) is a * -127, finite).
template <class V>
inline typename V::F fastPow(typename V::F x, typename V::F a) {
  return fastExp2<V>(a * fastLog2<V>(x));
}

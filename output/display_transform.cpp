#include "output/display_transform.h"

#include <atomic>

#include "output/display_transform_kernel.h"
#include "output/srgb_quantize.h"
#include "output/tonemap.h"

namespace tessera {
namespace {

std::atomic<bool> force_scalar{false};

}  // namespace

void displayRow8Scalar(Tonemap op, double scale, const float* r, const float* g, const float* b,
                       std::size_t n, unsigned char* out) {
  const Srgb8Table& srgb8 = srgb8Table();
  for (std::size_t x = 0; x < n; ++x) {
    const glm::dvec3 mapped = displayColor(op, scale, r[x], g[x], b[x]);
    for (int c = 0; c < 3; ++c)
      out[3 * x + std::size_t(c)] = static_cast<unsigned char>(srgbQuantize8(srgb8, mapped[c]));
  }
}

Isa displayRowIsa() {
  if (force_scalar.load(std::memory_order_relaxed)) return Isa::Scalar;
  return isaAvailable(Isa::Avx512) ? Isa::Avx512 : Isa::Scalar;
}

void forceScalarDisplayRows(bool scalar) { force_scalar.store(scalar, std::memory_order_relaxed); }

void displayRow8(Isa isa, Tonemap op, double scale, const float* r, const float* g,
                 const float* b, std::size_t n, unsigned char* out) {
#if TESSERA_HAVE_AVX512
  if (isa == Isa::Avx512) return displayRow8Avx512(op, scale, r, g, b, n, out);
#else
  (void)isa;
#endif
  displayRow8Scalar(op, scale, r, g, b, n, out);
}

}  // namespace tessera

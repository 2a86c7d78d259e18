// tessera_exr_diff: how far two beauty EXRs (R, G, B, A, as tessera render
// and tessera_llvmpipe write them) are apart, for bench/results/llvmpipe.md:
//
//   tessera_exr_diff A.exr B.exr
//
// Coverage: the pixels covered (A > 0) in one file and not in the other.
// Over the pixels covered in both: the mean and the largest absolute RGB
// difference (of every channel), the mean of A's values for scale, and how
// many pixels differ by more than 1e-3 and 1e-2 in some channel; both
// files' values at the largest difference. Then every other channel both
// files have (the AOVs: Z, N.*, P.*, albedo.*): its mean and largest
// absolute difference over the pixels covered in both.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <tessera/image_output.h>

using namespace tessera;

namespace {

struct Beauty {
  int width = 0, height = 0;
  std::vector<float> rgba[4];
  std::vector<std::pair<std::string, std::vector<float>>> aovs;  // the other float channels
};

Expected<Beauty> readBeauty(const char* path) {
  Expected<ExrImage> exr = readExr(path);
  if (!exr) return exr.error();
  Beauty b;
  b.width = exr->data_window.width();
  b.height = exr->data_window.height();
  const size_t n = size_t(b.width) * size_t(b.height);
  const char* names[4] = {"R", "G", "B", "A"};
  for (int c = 0; c < 4; ++c) {
    auto it = std::find_if(exr->channels.begin(), exr->channels.end(),
                           [&](const ExrChannelPixels& ch) { return ch.name == names[c]; });
    if (it == exr->channels.end() || it->type != ExrPixelType::Float || it->bytes.size() != n * 4)
      return makeError(ErrorKind::Scene, std::string(path) + ": no float channel " + names[c]);
    b.rgba[c].resize(n);
    std::memcpy(b.rgba[c].data(), it->bytes.data(), n * 4);
  }
  for (const ExrChannelPixels& ch : exr->channels) {
    if (ch.type != ExrPixelType::Float || ch.bytes.size() != n * 4) continue;
    if (ch.name == "R" || ch.name == "G" || ch.name == "B" || ch.name == "A") continue;
    std::vector<float> v(n);
    std::memcpy(v.data(), ch.bytes.data(), n * 4);
    b.aovs.emplace_back(ch.name, std::move(v));
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fputs("usage: tessera_exr_diff A.exr B.exr\n", stderr);
    return 2;
  }
  Expected<Beauty> a = readBeauty(argv[1]), b = readBeauty(argv[2]);
  for (const Expected<Beauty>* e : {&a, &b}) {
    if (!*e) {
      std::fprintf(stderr, "tessera_exr_diff: %s\n", e->error().message.c_str());
      return 3;
    }
  }
  if (a->width != b->width || a->height != b->height) {
    std::fprintf(stderr, "tessera_exr_diff: %dx%d against %dx%d\n", a->width, a->height,
                 b->width, b->height);
    return 3;
  }
  const size_t n = size_t(a->width) * size_t(a->height);
  size_t covered_a = 0, covered_b = 0, both = 0, only_a = 0, only_b = 0, over_1e3 = 0, over_1e2 = 0;
  double sum = 0, sum_a = 0, worst = 0;
  size_t worst_at = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool ca = a->rgba[3][i] > 0.0f, cb = b->rgba[3][i] > 0.0f;
    covered_a += ca;
    covered_b += cb;
    if (ca != cb) {
      (ca ? only_a : only_b)++;
      continue;
    }
    if (!ca) continue;
    ++both;
    double pixel_worst = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = std::fabs(double(a->rgba[c][i]) - double(b->rgba[c][i]));
      sum += d;
      sum_a += std::fabs(double(a->rgba[c][i]));
      pixel_worst = std::max(pixel_worst, d);
    }
    over_1e3 += pixel_worst > 1e-3;
    over_1e2 += pixel_worst > 1e-2;
    if (pixel_worst > worst) {
      worst = pixel_worst;
      worst_at = i;
    }
  }
  const double channels = 3.0 * double(std::max<size_t>(both, 1));
  std::printf("size %dx%d\n", a->width, a->height);
  std::printf("covered: A %zu, B %zu, both %zu; only in A %zu, only in B %zu (%.4f%% of the covered)\n",
              covered_a, covered_b, both, only_a, only_b,
              100.0 * double(only_a + only_b) / double(std::max<size_t>(covered_a, 1)));
  std::printf("over the pixels covered in both: mean |A-B| %.3g (mean |A| %.3g, %.3g%% of it), "
              "max |A-B| %.3g at (%zu, %zu)\n",
              sum / channels, sum_a / channels, 100.0 * sum / std::max(sum_a, 1e-30), worst,
              worst_at % size_t(a->width), worst_at / size_t(a->width));
  if (worst > 0)
    std::printf("at the largest difference: A (%.4g, %.4g, %.4g), B (%.4g, %.4g, %.4g)\n",
                a->rgba[0][worst_at], a->rgba[1][worst_at], a->rgba[2][worst_at],
                b->rgba[0][worst_at], b->rgba[1][worst_at], b->rgba[2][worst_at]);
  std::printf("pixels differing by more than 1e-3: %zu (%.4f%%), more than 1e-2: %zu (%.4f%%)\n",
              over_1e3, 100.0 * double(over_1e3) / double(std::max<size_t>(both, 1)), over_1e2,
              100.0 * double(over_1e2) / double(std::max<size_t>(both, 1)));
  // The AOV channels both files have (tessera render --aov, tessera_llvmpipe --aov).
  for (const auto& [name, va] : a->aovs) {
    auto it = std::find_if(b->aovs.begin(), b->aovs.end(), [&](const auto& c) { return c.first == name; });
    if (it == b->aovs.end()) continue;
    const std::vector<float>& vb = it->second;
    double channel_sum = 0, channel_worst = 0;
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!(a->rgba[3][i] > 0.0f && b->rgba[3][i] > 0.0f)) continue;
      const double d = std::fabs(double(va[i]) - double(vb[i]));
      channel_sum += d;
      channel_worst = std::max(channel_worst, d);
      ++count;
    }
    std::printf("%s: mean |A-B| %.3g, max %.3g over the %zu pixels covered in both\n", name.c_str(),
                channel_sum / double(std::max<size_t>(count, 1)), channel_worst, count);
  }
  return 0;
}

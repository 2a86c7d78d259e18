#include "app/frames.h"

#include <charconv>
#include <cstdio>
#include <set>
#include <string_view>
#include <system_error>

namespace tessera::cli {
namespace {

constexpr size_t kMaxFrames = 1000000;
constexpr int kMaxPad = 32;

Error usage(const std::string& message) { return makeError(ErrorKind::Usage, message); }

// A signed integer at the start of `s`, advancing it.
bool takeInt(std::string_view& s, long long& value) {
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin) return false;
  s.remove_prefix(size_t(ptr - begin));
  return true;
}

bool fitsInt(long long v) { return v >= -2147483647LL && v <= 2147483647LL; }

// Calls f(pad, is_pattern, literal) for each piece of a pattern path; returns
// an error message for a malformed '%'.
template <class F>
std::string scanPattern(const std::string& s, F&& f) {
  size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '#') {
      size_t j = i;
      while (j < s.size() && s[j] == '#') ++j;
      if (j - i > size_t(kMaxPad)) return "a frame pattern of more than 32 '#'";
      f(int(j - i), true, std::string_view{});
      i = j;
    } else if (s[i] == '%') {
      if (i + 1 < s.size() && s[i + 1] == '%') {
        f(0, false, std::string_view("%"));
        i += 2;
        continue;
      }
      size_t j = i + 1;
      int pad = 0;
      if (j < s.size() && s[j] == '0') {
        ++j;
        size_t k = j;
        while (k < s.size() && s[k] >= '0' && s[k] <= '9') ++k;
        if (k == j) return "'%0' must be followed by a width and 'd' (%04d)";
        long long w = 0;
        std::string_view digits(s.data() + j, k - j);
        if (!takeInt(digits, w) || w > kMaxPad) return "a frame pattern wider than 32";
        pad = int(w);
        j = k;
      }
      if (j >= s.size() || s[j] != 'd')
        return "'%' starts a frame pattern: %d or %04d (write %% for a '%')";
      f(pad, true, std::string_view{});
      i = j + 1;
    } else {
      size_t j = i;
      while (j < s.size() && s[j] != '#' && s[j] != '%') ++j;
      f(0, false, std::string_view(s.data() + i, j - i));
      i = j;
    }
  }
  return {};
}

}  // namespace

Expected<std::vector<int>> parseFrameSpec(const std::string& spec) {
  auto bad = [&](const std::string& why) {
    return usage("--frames '" + spec + "': " + why +
                 " (expected e.g. 7, 1-100, 1-100x2, 1,5,10-20)");
  };
  if (spec.empty()) return bad("no frames");
  std::vector<int> frames;
  std::set<int> seen;
  size_t start = 0;
  while (true) {
    const size_t comma = spec.find(',', start);
    const std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos
                                                                           : comma - start);
    std::string_view s(item);
    long long a = 0, b = 0, step = 1;
    if (s.empty()) return bad("an empty item");
    if (!takeInt(s, a) || !fitsInt(a)) return bad("'" + item + "' is not a frame or a range");
    b = a;
    if (!s.empty()) {
      if (s.front() != '-') return bad("'" + item + "' is not a frame or a range");
      s.remove_prefix(1);
      if (!takeInt(s, b) || !fitsInt(b)) return bad("'" + item + "' is not a frame or a range");
      if (!s.empty()) {
        if (s.front() != 'x') return bad("'" + item + "' is not a frame or a range");
        s.remove_prefix(1);
        if (s.empty() || s.front() == '-' || s.front() == '+' || !takeInt(s, step) || !s.empty())
          return bad("'" + item + "': the step after 'x' must be a whole number >= 1");
        if (step < 1 || step > 2147483647LL)
          return bad("'" + item + "': the step after 'x' must be a whole number >= 1");
      }
      if (b < a) return bad("'" + item + "' ends before it starts");
    }
    for (long long f = a; f <= b; f += step) {
      if (frames.size() >= kMaxFrames) return bad("more than 1,000,000 frames");
      if (!seen.insert(int(f)).second) return bad("frame " + std::to_string(f) + " listed twice");
      frames.push_back(int(f));
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return frames;
}

bool hasFramePattern(const std::filesystem::path& path) {
  bool found = false;
  const std::string error = scanPattern(path.string(), [&](int, bool pattern, std::string_view) {
    found = found || pattern;
  });
  return found || !error.empty();
}

Status checkFramePattern(const std::filesystem::path& path) {
  const std::string error = scanPattern(path.string(), [](int, bool, std::string_view) {});
  if (!error.empty()) return usage(path.string() + ": " + error);
  return {};
}

std::filesystem::path framePath(const std::filesystem::path& path, int frame) {
  std::string out;
  const std::string error =
      scanPattern(path.string(), [&](int pad, bool pattern, std::string_view literal) {
        if (!pattern) {
          out += literal;
          return;
        }
        char buffer[48];
        std::snprintf(buffer, sizeof buffer, "%0*d", pad, frame);
        out += buffer;
      });
  if (!error.empty()) return path;  // checkFramePattern refuses such a path first
  return out;
}

}  // namespace tessera::cli

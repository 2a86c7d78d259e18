// The strict JSON reader of scene/json_reader.h: what it accepts mirrors
// nlohmann::json's lexer (json/detail/input/lexer.hpp, 3.11): the string
// rules of scan_string, the number grammar and integer/float split of
// scan_number, and the parser's refusal of numbers that overflow a double.
#include "scene/json_reader.h"

#include <locale.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace tessera::json {
namespace {

int hexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Four hex digits at p (p + 4 <= end checked by the caller).
int hex4(const char* p) {
  int v = 0;
  for (int k = 0; k < 4; ++k) {
    const int d = hexDigit(p[k]);
    if (d < 0) return -1;
    v = v * 16 + d;
  }
  return v;
}

void appendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// The length of the well-formed UTF-8 sequence at p (RFC 3629, as the lexer
// checks it: no overlong forms, no surrogates, nothing past U+10FFFF), 0
// when there is none.
size_t utf8Length(const unsigned char* p, const unsigned char* end) {
  const unsigned char c = p[0];
  auto in = [&](size_t k, unsigned char lo, unsigned char hi) {
    return p + k < end && p[k] >= lo && p[k] <= hi;
  };
  if (c >= 0xC2 && c <= 0xDF) return in(1, 0x80, 0xBF) ? 2 : 0;
  if (c == 0xE0) return in(1, 0xA0, 0xBF) && in(2, 0x80, 0xBF) ? 3 : 0;
  if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF)
    return in(1, 0x80, 0xBF) && in(2, 0x80, 0xBF) ? 3 : 0;
  if (c == 0xED) return in(1, 0x80, 0x9F) && in(2, 0x80, 0xBF) ? 3 : 0;
  if (c == 0xF0) return in(1, 0x90, 0xBF) && in(2, 0x80, 0xBF) && in(3, 0x80, 0xBF) ? 4 : 0;
  if (c >= 0xF1 && c <= 0xF3)
    return in(1, 0x80, 0xBF) && in(2, 0x80, 0xBF) && in(3, 0x80, 0xBF) ? 4 : 0;
  if (c == 0xF4) return in(1, 0x80, 0x8F) && in(2, 0x80, 0xBF) && in(3, 0x80, 0xBF) ? 4 : 0;
  return 0;
}

// strtod in the "C" locale, as nlohmann's (which swaps in the locale's
// decimal point) amounts to; only for the literals from_chars leaves out of
// range.
double strtodC(const char* begin, const char* end) {
  static const locale_t c_locale = newlocale(LC_ALL_MASK, "C", static_cast<locale_t>(0));
  std::string token(begin, end);
  return strtod_l(token.c_str(), nullptr, c_locale);
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

bool Reader::string(std::string* out) {
  if (peek() != '"') return false;
  const char* s = ++p_;
  while (s != end_) {
    const unsigned char c = static_cast<unsigned char>(*s);
    if (c == '"') {
      if (out) out->assign(p_, s);
      p_ = s + 1;
      return true;
    }
    if (c == '\\' || c < 0x20 || c >= 0x80) return stringSlow(s, out);
    ++s;
  }
  return false;
}

// From `from` on, the string at p_ has escapes or non-ASCII bytes.
bool Reader::stringSlow(const char* from, std::string* out) {
  std::string local;
  std::string& text = out ? *out : local;
  text.assign(p_, from);
  const char* s = from;
  while (s != end_) {
    const unsigned char c = static_cast<unsigned char>(*s);
    if (c == '"') {
      p_ = s + 1;
      return true;
    }
    if (c < 0x20) return false;  // control characters must be escaped
    if (c >= 0x80) {
      const size_t n = utf8Length(reinterpret_cast<const unsigned char*>(s),
                                  reinterpret_cast<const unsigned char*>(end_));
      if (n == 0) return false;
      if (out) text.append(s, n);
      s += n;
      continue;
    }
    if (c != '\\') {
      if (out) text += static_cast<char>(c);
      ++s;
      continue;
    }
    if (end_ - s < 2) return false;
    const char e = s[1];
    s += 2;
    char simple = 0;
    switch (e) {
      case '"':
        simple = '"';
        break;
      case '\\':
        simple = '\\';
        break;
      case '/':
        simple = '/';
        break;
      case 'b':
        simple = '\b';
        break;
      case 'f':
        simple = '\f';
        break;
      case 'n':
        simple = '\n';
        break;
      case 'r':
        simple = '\r';
        break;
      case 't':
        simple = '\t';
        break;
      case 'u':
        break;
      default:
        return false;
    }
    if (e != 'u') {
      if (out) text += simple;
      continue;
    }
    if (end_ - s < 4) return false;
    const int unit = hex4(s);
    if (unit < 0) return false;
    s += 4;
    uint32_t cp = static_cast<uint32_t>(unit);
    if (unit >= 0xD800 && unit <= 0xDBFF) {  // a high surrogate needs its low half
      if (end_ - s < 6 || s[0] != '\\' || s[1] != 'u') return false;
      const int low = hex4(s + 2);
      if (low < 0xDC00 || low > 0xDFFF) return false;
      s += 6;
      cp = 0x10000 + ((static_cast<uint32_t>(unit) - 0xD800) << 10) +
           (static_cast<uint32_t>(low) - 0xDC00);
    } else if (unit >= 0xDC00 && unit <= 0xDFFF) {
      return false;  // a low surrogate alone
    }
    if (out) appendUtf8(text, cp);
  }
  return false;
}

bool Reader::key(std::string_view& out, std::string& scratch) {
  if (peek() != '"') return false;
  const char* s = p_ + 1;
  while (s != end_) {
    const unsigned char c = static_cast<unsigned char>(*s);
    if (c == '"') {
      out = std::string_view(p_ + 1, static_cast<size_t>(s - p_ - 1));
      p_ = s + 1;
      return consume(':');
    }
    if (c == '\\' || c < 0x20 || c >= 0x80) {
      if (!string(&scratch)) return false;
      out = scratch;
      return consume(':');
    }
    ++s;
  }
  return false;
}

bool Reader::number(Number& out) {
  skipSpace();
  const char* s = p_;
  const char* start = s;
  const bool negative = s != end_ && *s == '-';
  if (negative) ++s;
  if (s == end_) return false;
  if (*s == '0') {
    ++s;
  } else if (*s >= '1' && *s <= '9') {
    while (s != end_ && isDigit(*s)) ++s;
  } else {
    return false;
  }
  bool real = false;
  if (s != end_ && *s == '.') {
    ++s;
    if (s == end_ || !isDigit(*s)) return false;
    while (s != end_ && isDigit(*s)) ++s;
    real = true;
  }
  if (s != end_ && (*s == 'e' || *s == 'E')) {
    ++s;
    if (s != end_ && (*s == '+' || *s == '-')) ++s;
    if (s == end_ || !isDigit(*s)) return false;
    while (s != end_ && isDigit(*s)) ++s;
    real = true;
  }
  if (!real) {
    // nlohmann: strtoll / strtoull when the value fits, else a double.
    if (negative) {
      int64_t v = 0;
      const auto r = std::from_chars(start, s, v);
      if (r.ec == std::errc() && r.ptr == s) {
        out.kind = Number::Integer;
        out.integer = v;
        p_ = s;
        return true;
      }
    } else {
      uint64_t v = 0;
      const auto r = std::from_chars(start, s, v);
      if (r.ec == std::errc() && r.ptr == s) {
        out.kind = Number::Unsigned;
        out.unsigned_ = v;
        p_ = s;
        return true;
      }
    }
  }
  double v = 0.0;
  const auto r = std::from_chars(start, s, v);
  if (r.ec == std::errc::result_out_of_range) {
    v = strtodC(start, s);  // underflow gives +-0 (or a subnormal) as strtod does
  } else if (r.ec != std::errc() || r.ptr != s) {
    return false;
  }
  if (!std::isfinite(v)) return false;  // nlohmann: "number overflow"
  out.kind = Number::Float;
  out.real = v;
  p_ = s;
  return true;
}

bool Reader::literal(char& out) {
  const char c = peek();
  const char* text = c == 't' ? "true" : c == 'f' ? "false" : c == 'n' ? "null" : nullptr;
  if (text == nullptr) return false;
  const size_t n = std::strlen(text);
  if (static_cast<size_t>(end_ - p_) < n || std::memcmp(p_, text, n) != 0) return false;
  p_ += n;
  out = c;
  return true;
}

bool Reader::skipValue() {
  std::string open;  // the containers around the cursor, '{' or '['
  std::string_view unused;
  for (;;) {
    // A value.
    const char c = peek();
    if (c == '{' || c == '[') {
      ++p_;
      if (consume(c == '{' ? '}' : ']')) {
        // empty: a complete value, closed below
      } else {
        open += c;
        if (c == '{' && !key(unused, key_scratch_)) return false;
        continue;
      }
    } else if (c == '"') {
      if (!string(nullptr)) return false;
    } else if (c == 't' || c == 'f' || c == 'n') {
      char which = 0;
      if (!literal(which)) return false;
    } else {
      Number n;
      if (!number(n)) return false;
    }
    // After a value: the next one in its container, or the container's end.
    for (;;) {
      if (open.empty()) return true;
      const char top = open.back();
      if (consume(',')) {
        if (top == '{' && !key(unused, key_scratch_)) return false;
        break;
      }
      if (!consume(top == '{' ? '}' : ']')) return false;
      open.pop_back();
    }
  }
}

// A string's end: the first quote not escaped (preceded by an even number of
// backslashes). memchr finds the candidates, so long strings (data URIs)
// pass at memory speed.
bool Reader::skipStringLoosely() {
  const char* s = p_ + 1;  // after the opening quote
  for (;;) {
    const void* hit = std::memchr(s, '"', static_cast<size_t>(end_ - s));
    if (hit == nullptr) return false;
    const char* q = static_cast<const char*>(hit);
    size_t backslashes = 0;
    for (const char* b = q; b > p_ + 1 && b[-1] == '\\'; --b) ++backslashes;
    if (backslashes % 2 == 0) {
      p_ = q + 1;
      return true;
    }
    s = q + 1;
  }
}

bool Reader::skipValueLoosely() {
  skipSpace();
  if (p_ == end_) return false;
  const char first = *p_;
  if (first == '"') return skipStringLoosely();
  if (first != '{' && first != '[') {  // a number or literal: up to the next delimiter
    const char* start = p_;
    while (p_ != end_ && std::strchr(",]} \t\r\n", *p_) == nullptr) ++p_;
    return p_ != start;
  }
  std::string open(1, first);
  ++p_;
  while (p_ != end_) {
    const char c = *p_;
    if (c == '"') {
      if (!skipStringLoosely()) return false;
      continue;
    }
    if (c == '{' || c == '[') {
      open += c;
    } else if (c == '}' || c == ']') {
      if (open.back() != (c == '}' ? '{' : '[')) return false;
      open.pop_back();
      if (open.empty()) {
        ++p_;
        return true;
      }
    }
    ++p_;
  }
  return false;
}

}  // namespace tessera::json

// A strict JSON reader over text in memory, for the loader's fast path
// (scene/gltf_fast_parse.cpp): it accepts no more than nlohmann::json::parse
// (what tinygltf parses with) accepts -- RFC 8259, UTF-8 checked in strings,
// surrogate pairs checked in \u escapes, no comments, finite numbers only --
// and classifies numbers as nlohmann does (an integer literal is a signed or
// unsigned 64-bit integer when it fits, else a double), so values read here
// are the values tinygltf would have seen. Anything it refuses is handed to
// tinygltf whole, which then reports the error as before.
//
// No allocation except in decoded strings and keys with escapes; nesting
// is followed with an explicit stack, so deep input cannot exhaust the
// call stack.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tessera::json {

// One number as nlohmann::json holds it.
struct Number {
  enum Kind : uint8_t { Integer, Unsigned, Float };
  Kind kind = Integer;
  int64_t integer = 0;     // Integer (negative literals)
  uint64_t unsigned_ = 0;  // Unsigned (non-negative literals)
  double real = 0.0;       // Float, and literals too large for 64 bits

  bool isInteger() const { return kind != Float; }
  // json::get<double>().
  double asDouble() const {
    return kind == Integer    ? static_cast<double>(integer)
           : kind == Unsigned ? static_cast<double>(unsigned_)
                              : real;
  }
  // tinygltf's GetInt and Value(int): static_cast<int>(get<int64_t>()),
  // wrapping as the conversions do (C++20: modulo 2^n).
  int asInt() const {
    const int64_t wide = kind == Integer ? integer : static_cast<int64_t>(unsigned_);
    return static_cast<int>(wide);
  }
};

class Reader {
 public:
  Reader(const char* begin, const char* end) : begin_(begin), p_(begin), end_(end) {}

  const char* pos() const { return p_; }
  size_t offset() const { return static_cast<size_t>(p_ - begin_); }
  bool atEnd() const { return p_ == end_; }

  void skipSpace() {
    while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
  }
  // The next character after white space, '\0' at the end.
  char peek() {
    skipSpace();
    return p_ == end_ ? '\0' : *p_;
  }
  // Skips white space and `c` when it is next.
  bool consume(char c) {
    if (peek() != c) return false;
    ++p_;
    return true;
  }

  // A string; `out` (when given) receives it decoded as UTF-8.
  bool string(std::string* out);
  // A string used as a key, then its ':'. `out` views the text itself when
  // the key has no escapes, else `scratch` holding it decoded.
  bool key(std::string_view& out, std::string& scratch);
  bool number(Number& out);
  // true, false or null: which one in `out` ('t', 'f', 'n').
  bool literal(char& out);
  // Any value, checked as strictly as the rest and discarded.
  bool skipValue();

  // Any value, skipped by matching quotes and brackets only (no check of
  // its content): for locating the parts of a document that nlohmann
  // parses itself afterwards, which then refuses what this let through.
  bool skipValueLoosely();

  // Calls member(key) for each member of the object at the cursor, which
  // must read the member's value; false when the object is malformed or
  // member returns false.
  template <class Member>
  bool object(Member&& member) {
    if (!consume('{')) return false;
    if (consume('}')) return true;
    std::string_view key_view;
    do {
      if (!key(key_view, key_scratch_)) return false;
      if (!member(key_view)) return false;
    } while (consume(','));
    return consume('}');
  }
  // Calls element() for each element of the array at the cursor.
  template <class Element>
  bool array(Element&& element) {
    if (!consume('[')) return false;
    if (consume(']')) return true;
    do {
      if (!element()) return false;
    } while (consume(','));
    return consume(']');
  }

 private:
  bool stringSlow(const char* from, std::string* out);
  bool skipStringLoosely();

  const char* begin_;
  const char* p_;
  const char* end_;
  std::string key_scratch_;
};

}  // namespace tessera::json

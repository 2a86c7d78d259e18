// scene/json_reader.h against nlohmann::json (what tinygltf parses with), the
// reference: the reader must accept no text nlohmann refuses, and read the
// same values -- numbers split into signed, unsigned and floating point as
// nlohmann splits them, strings decoded to the same bytes. Checked on
// chosen edge cases and on random texts and mutations of random documents.
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/json_reader.h"

namespace tessera {
namespace {

using json::Number;
using json::Reader;

bool nlohmannAccepts(const std::string& text) { return nlohmann::json::accept(text); }

// The reader's verdict on a whole text: one value, then only white space.
bool readerAccepts(const std::string& text) {
  Reader r(text.data(), text.data() + text.size());
  if (!r.skipValue()) return false;
  r.skipSpace();
  return r.atEnd();
}

TEST(JsonReader, NumbersAreSplitAndValuedAsNlohmannDoes) {
  const char* literals[] = {"0",
                            "-0",
                            "1",
                            "-1",
                            "123456789",
                            "2147483647",
                            "2147483648",
                            "-2147483649",
                            "9223372036854775807",
                            "9223372036854775808",
                            "-9223372036854775808",
                            "-9223372036854775809",
                            "18446744073709551615",
                            "18446744073709551616",
                            "123456789012345678901234567890",
                            "0.0",
                            "-0.0",
                            "1.5",
                            "1e3",
                            "1E+3",
                            "1e-3",
                            "-2.5e-10",
                            "0.1",
                            "3.141592653589793238462643",
                            "1e308",
                            "1.7976931348623157e308",
                            "4.9e-324",
                            "2e-324",
                            "1e-400",
                            "-1e-400",
                            "123.456e-5",
                            "0e0",
                            "5e0000000000000001"};
  for (const char* text : literals) {
    SCOPED_TRACE(text);
    const nlohmann::json ref = nlohmann::json::parse(text);
    Reader r(text, text + std::strlen(text));
    Number n;
    ASSERT_TRUE(r.number(n));
    EXPECT_TRUE(r.atEnd());
    if (ref.is_number_unsigned()) {
      ASSERT_EQ(n.kind, Number::Unsigned);
      EXPECT_EQ(n.unsigned_, ref.get<uint64_t>());
    } else if (ref.is_number_integer()) {
      ASSERT_EQ(n.kind, Number::Integer);
      EXPECT_EQ(n.integer, ref.get<int64_t>());
    } else {
      ASSERT_EQ(n.kind, Number::Float);
      const double a = n.real, b = ref.get<double>();
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << a << " vs " << b;
    }
    // tinygltf's GetInt (static_cast<int> of get<int64_t>) and GetNumber.
    if (ref.is_number_integer()) {
      EXPECT_EQ(n.asInt(), static_cast<int>(ref.get<int64_t>()));
    }
    const double a = n.asDouble(), b = ref.get<double>();
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << a << " vs " << b;
  }
}

TEST(JsonReader, RefusesWhatNlohmannRefuses) {
  const std::string texts[] = {"01",
                               "-",
                               "+1",
                               ".5",
                               "1.",
                               "1e",
                               "1e+",
                               "-01",
                               "0x10",
                               "1e400",
                               "-1e400",
                               "Infinity",
                               "NaN",
                               "tru",
                               "nul",
                               "falsey",
                               "[1,]",
                               "[,1]",
                               "{\"a\":1,}",
                               "{\"a\" 1}",
                               "{1: 2}",
                               "[1 2]",
                               "\"\\x\"",
                               "\"\\u12\"",
                               "\"\\ud800\"",
                               "\"\\udc00\"",
                               "\"\\ud800\\u0041\"",
                               "\"\x01\"",
                               "\"\x7f\"",
                               "\"\xC0\xAF\"",
                               "\"\xE0\x80\x80\"",
                               "\"\xED\xA0\x80\"",
                               "\"\xF4\x90\x80\x80\"",
                               "\"\xF5\x80\x80\x80\"",
                               "\"\xC3\"",
                               "\"abc",
                               "[",
                               "{",
                               "[1]]",
                               "[1] 2",
                               "{\"a\":[}]",
                               "\"\\ud83d\\ude00\"",
                               "\"caf\xC3\xA9\"",
                               "\"\\u0000\"",
                               "[[[[]]]]",
                               "{\"\":{}}",
                               " 1 ",
                               "\t[\r\n]\n",
                               "[1,2]x",
                               "/*c*/1",
                               "[1]//"};
  for (const std::string& text : texts) {
    SCOPED_TRACE(text);
    EXPECT_EQ(readerAccepts(text), nlohmannAccepts(text));
  }
}

TEST(JsonReader, StringsDecodeToNlohmannsBytes) {
  const std::string texts[] = {"\"plain\"",
                               "\"\\\"\\\\\\/\\b\\f\\n\\r\\t\"",
                               "\"\\u00e9\\u20AC\"",
                               "\"\\ud83d\\ude00 smile\"",
                               "\"caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80\"",
                               "\"nul \\u0000 inside\"",
                               "\"\x7f\""};
  for (const std::string& text : texts) {
    SCOPED_TRACE(text);
    Reader r(text.data(), text.data() + text.size());
    std::string out;
    ASSERT_TRUE(r.string(&out));
    EXPECT_EQ(out, nlohmann::json::parse(text).get<std::string>());
  }
}

// Random bytes between quotes: accepted exactly when nlohmann accepts the
// string, decoded to the same bytes.
TEST(JsonReader, RandomStringsAgreeWithNlohmann) {
  std::mt19937 rng(13);
  const char alphabet[] = {'a',    'Z',    ' ',    '\\',   '"',    'u',    'd',    '8',
                           '0',    'c',    'F',    'n',    '/',    '\x01', '\x1f', '\x7f',
                           '\xC3', '\xA9', '\xE2', '\x82', '\xAC', '\xED', '\xA0', '\xF0',
                           '\x9F', '\x98', '\xF4', '\x90', '\xC0'};
  int accepted = 0;
  for (int k = 0; k < 20000; ++k) {
    std::string text = "\"";
    const int n = std::uniform_int_distribution<int>(0, 12)(rng);
    for (int i = 0; i < n; ++i)
      text += alphabet[std::uniform_int_distribution<size_t>(0, sizeof alphabet - 1)(rng)];
    text += "\"";
    SCOPED_TRACE(text);
    Reader r(text.data(), text.data() + text.size());
    std::string out;
    const bool ok = r.string(&out) && r.atEnd();
    ASSERT_EQ(ok, nlohmannAccepts(text));
    if (ok) {
      ++accepted;
      ASSERT_EQ(out, nlohmann::json::parse(text).get<std::string>());
    }
  }
  EXPECT_GT(accepted, 2000);
}

std::string randomValue(std::mt19937& rng, int depth) {
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  switch (pick(depth > 0 ? 9 : 6)) {
    case 0:
      return "null";
    case 1:
      return pick(2) ? "true" : "false";
    case 2:
      return std::to_string(pick(2000) - 1000);
    case 3:
      return "-1.25e" + std::to_string(pick(40) - 20);
    case 4:
      return "\"s\\u00e9\\n\"";
    case 5:
      return "\"\"";
    case 6:
    case 7: {
      std::string s = "[";
      for (int i = 0, n = pick(4); i < n; ++i) s += (i ? ", " : "") + randomValue(rng, depth - 1);
      return s + "]";
    }
    default: {
      std::string s = "{";
      for (int i = 0, n = pick(4); i < n; ++i)
        s += (i ? ",\n" : "") + std::string("\"k") + std::to_string(i) +
             "\": " + randomValue(rng, depth - 1);
      return s + "}";
    }
  }
}

// Random documents and single-byte mutations of them (a byte dropped,
// doubled or replaced): the reader's verdict is nlohmann's.
TEST(JsonReader, RandomDocumentsAndMutationsAgreeWithNlohmann) {
  std::mt19937 rng(29);
  const char replacements[] = {'{', '}', '[', ']', ',', ':', '"',   '\\',
                               '0', '-', 'e', '.', ' ', 'x', '\x01'};
  int refused = 0;
  for (int k = 0; k < 3000; ++k) {
    const std::string doc = randomValue(rng, 4);
    ASSERT_TRUE(readerAccepts(doc)) << doc;
    ASSERT_TRUE(nlohmannAccepts(doc)) << doc;
    std::string mutated = doc;
    const size_t at = std::uniform_int_distribution<size_t>(0, doc.size() - 1)(rng);
    switch (k % 3) {
      case 0:
        mutated.erase(at, 1);
        break;
      case 1:
        mutated.insert(at, 1, doc[at]);
        break;
      default:
        mutated[at] =
            replacements[std::uniform_int_distribution<size_t>(0, sizeof replacements - 1)(rng)];
    }
    SCOPED_TRACE(mutated);
    const bool ok = nlohmannAccepts(mutated);
    ASSERT_EQ(readerAccepts(mutated), ok);
    refused += !ok;
  }
  EXPECT_GT(refused, 500);
}

// skipValueLoosely finds the end of any valid value, strings with escaped
// quotes and brackets inside included, and stops where it should.
TEST(JsonReader, LooseSkipFindsTheEndOfValidValues) {
  std::mt19937 rng(31);
  for (int k = 0; k < 2000; ++k) {
    const std::string value = randomValue(rng, 4);
    const std::string text = value + " ,\"rest\"";
    Reader r(text.data(), text.data() + text.size());
    ASSERT_TRUE(r.skipValueLoosely()) << text;
    EXPECT_EQ(r.offset(), value.size()) << text;
  }
  const std::string tricky = R"("a \" ] } \\" , 1)";
  Reader r(tricky.data(), tricky.data() + tricky.size());
  ASSERT_TRUE(r.skipValueLoosely());
  EXPECT_EQ(r.offset(), std::string(R"("a \" ] } \\")").size());
  const std::string mismatched = "[1, 2}";
  Reader m(mismatched.data(), mismatched.data() + mismatched.size());
  EXPECT_FALSE(m.skipValueLoosely());
}

// Deep nesting is followed without recursion.
TEST(JsonReader, DeepNestingDoesNotRecurse) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  EXPECT_TRUE(readerAccepts(deep));
  const std::string unclosed = std::string(200000, '[') + std::string(199999, ']');
  EXPECT_FALSE(readerAccepts(unclosed));
}

}  // namespace
}  // namespace tessera

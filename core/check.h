// Checks of internal contracts: a failed check is a bug in Tessera, not bad
// input, so it prints the expression, the values and the place, and aborts.
// Bad input is reported with core/error.h instead.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace tessera::detail {

[[noreturn]] inline void checkFailed(const char* file, int line, const char* expr,
                                     const std::string& values) {
  std::fprintf(stderr, "tessera: internal check failed at %s:%d: %s %s\n", file, line,
               expr, values.c_str());
  std::abort();
}

template <class A, class B>
std::string describePair(const A& a, const B& b) {
  std::ostringstream out;
  out << "(" << a << " vs " << b << ")";
  return out.str();
}

}  // namespace tessera::detail

#define TESSERA_CHECK(cond)                                                 \
  do {                                                                      \
    if (!(cond)) ::tessera::detail::checkFailed(__FILE__, __LINE__, #cond, ""); \
  } while (0)

// Checks a binary relation and prints both operands when it fails.
#define TESSERA_CHECK_OP(a, op, b)                                             \
  do {                                                                         \
    const auto& check_a_ = (a);                                                \
    const auto& check_b_ = (b);                                                \
    if (!(check_a_ op check_b_))                                               \
      ::tessera::detail::checkFailed(__FILE__, __LINE__, #a " " #op " " #b,    \
                                     ::tessera::detail::describePair(check_a_, check_b_)); \
  } while (0)

#define TESSERA_CHECK_EQ(a, b) TESSERA_CHECK_OP(a, ==, b)
#define TESSERA_CHECK_LT(a, b) TESSERA_CHECK_OP(a, <, b)
#define TESSERA_CHECK_LE(a, b) TESSERA_CHECK_OP(a, <=, b)

// Errors as values.
//
// Two kinds of failure are kept apart in Tessera. Bad user input (a scene
// file, a command-line argument, an output path) is reported with an Error
// whose message names the file and the problem; callers get it back as the
// error side of an Expected<T>. Broken internal contracts are checked with
// TESSERA_CHECK (an internal check), which prints the values and aborts.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace tessera {

// What went wrong, coarse enough to map onto the CLI's exit codes.
enum class ErrorKind {
  Usage = 2,     // bad arguments or settings from the caller
  Scene = 3,     // the scene file is unreadable or invalid
  Output = 4,    // an output file could not be written
  Resource = 5,  // a size or memory limit would be exceeded
  Cancelled = 6,  // the caller asked the render to stop (RenderControl::cancel)
};

struct Error {
  ErrorKind kind = ErrorKind::Usage;
  std::string message;  // one line: "<file>: <problem>" where a file is involved
};

inline Error makeError(ErrorKind kind, std::string message) {
  return Error{kind, std::move(message)};
}

// A value or an Error (std::expected is C++23; this is the part we need).
template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::move(value)) {}  // NOLINT: implicit by design
  Expected(Error error) : state_(std::move(error)) {}  // NOLINT

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, Error> state_;
};

// Expected<void>: success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace tessera

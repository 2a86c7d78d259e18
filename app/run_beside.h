// Two jobs at once: one on a thread of its own, the other on the caller's.
#pragma once

#include <exception>
#include <system_error>
#include <thread>
#include <utility>

namespace tessera::cli {

// Runs `beside` on a new thread while `here` runs on this one, waits for
// both and returns what `here` returned. An exception from either is
// rethrown here (`here`'s first), after both have stopped. Where no thread
// can be started, runs `beside` and then `here` on this thread.
template <class Beside, class Here>
auto runBeside(Beside&& beside, Here&& here) {
  std::exception_ptr beside_error;
  std::thread thread;
  try {
    thread = std::thread([&] {
      try {
        beside();
      } catch (...) {
        beside_error = std::current_exception();
      }
    });
  } catch (const std::system_error&) {
    beside();
    return here();
  }
  auto result = [&] {
    try {
      return here();
    } catch (...) {
      thread.join();
      throw;
    }
  }();
  thread.join();
  if (beside_error) std::rethrow_exception(beside_error);
  return result;
}

}  // namespace tessera::cli

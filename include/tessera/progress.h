// Progress and cancellation of a render, reported to the caller.
//
// The renderer calls a ProgressListener from its worker threads: begin() and
// end() once per stage ("geometry", "gbuffer", then one per variant), in
// order, from the thread that called Renderer::render; advance() from any
// thread, as pieces of the stage finish. A listener must be thread-safe for
// advance(). The library itself never prints.
#pragma once

#include <atomic>
#include <cstddef>
#include <string_view>

namespace tessera {

class ProgressListener {
 public:
  virtual ~ProgressListener() = default;
  // A stage of `total` units of work starts.
  virtual void begin(std::string_view stage, size_t total) = 0;
  // `units` more units of the current stage are done (any thread).
  virtual void advance(size_t units) = 0;
  // The current stage is finished.
  virtual void end() = 0;
};

// A flag the caller sets (from any thread, a signal handler included: it is
// lock-free) to stop a render. The renderer looks at it between stages and
// before each raster and lighting tile; a render it stopped returns
// ErrorKind::Cancelled and leaves the frame's contents unspecified.
using CancelFlag = std::atomic<bool>;
static_assert(CancelFlag::is_always_lock_free);

}  // namespace tessera

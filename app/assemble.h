// tessera assemble: the EXRs of regions of one frame (tessera render
// --region) joined into the whole frame.
#pragma once

#include <tessera/error.h>

#include "app/cli_options.h"

namespace tessera::cli {

// Reads every part, checks that they share the display window and the
// channels (names and types) and tile the display window exactly, and
// writes the frame (writeExrImage: for parts of one render, the full
// render's file). A part that cannot be read is a Scene error (exit 3);
// parts that do not fit together a Usage error naming them (exit 2); the
// output an Output error (exit 4). Nothing is written on error.
Status assembleExrs(const AssembleOptions& options);

}  // namespace tessera::cli

// SIGINT and SIGTERM for the CLI (what Ctrl-C, Slurm's scancel, preemption
// and time limits send before SIGKILL): the first one asks the render to
// stop, a second one exits at once.
#pragma once

#include <tessera/progress.h>

namespace tessera::cli {

// Installs the handlers (SA_RESTART). The first SIGINT or SIGTERM sets
// stopFlag(), which the renderer reads between stages and tiles; the caller
// then finishes or drops the frame in hand and exits with stopExitCode().
// A second one removes the temporary output files
// (removeTemporaryOutputFiles) and calls _exit(128 + signal). With
// `immediate` (work that does not look at the flag) the first one does that.
void installStopSignals(bool immediate = false);

// The flag to pass as RenderControl::cancel.
const CancelFlag& stopFlag();

// The first signal received, or 0.
int stopSignal();

// 128 + the signal: 130 for SIGINT, 143 for SIGTERM (the shell's convention).
int stopExitCode();

}  // namespace tessera::cli

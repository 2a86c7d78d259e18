// Frame sequences on the command line: frame lists (--frames) and output
// file patterns (out/beauty.####.exr, out/beauty.%04d.exr), as Nuke,
// Blender and husk write them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <tessera/error.h>

namespace tessera::cli {

// A comma list of items, each one of
//   N        one frame (may be negative: -5)
//   A-B      A to B inclusive, A <= B (-10--5, -5-5)
//   A-BxS    every S-th frame from A while <= B, S >= 1
// e.g. "7", "1-100", "1-100x2", "1,5,10-20". Frames come in the order
// given; a frame listed twice, an empty item or a range that ends before it
// starts is a usage error, as is a list of more than 1,000,000 frames.
Expected<std::vector<int>> parseFrameSpec(const std::string& spec);

// True when `path` holds a frame pattern: a run of '#' or a printf-style
// %d / %0Nd.
bool hasFramePattern(const std::filesystem::path& path);

// Checks the patterns in `path` (a '%' that is not %d, %0Nd or %%, a width
// over 32): a usage error naming the path.
Status checkFramePattern(const std::filesystem::path& path);

// `path` with every pattern replaced by `frame`: a run of N '#' is %0Nd,
// %0Nd zero-pads to N characters (the sign counts, as in printf: -5 with
// #### is -005), %d is the bare number, %% a '%'. A wider number is never
// truncated (12345 with ## is 12345). A path with no pattern is returned
// as it is.
std::filesystem::path framePath(const std::filesystem::path& path, int frame);

}  // namespace tessera::cli

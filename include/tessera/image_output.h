// Writing frames to disk: OpenEXR (linear float, beauty plus AOV channels)
// and PNG (display image: exposed, tone mapped, sRGB, 8 or 16 bits).
//
// Every writer writes to a temporary file in the target folder and renames
// it into place only when the whole file was written, so a failed write
// leaves no partial file and never destroys an existing one.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <tessera/error.h>
#include <tessera/image.h>
#include <tessera/math.h>

namespace tessera {

// OpenEXR's compressions. Lossless: none; rle (run lengths); zips and zip
// (zlib over 1 and 16 scanlines, after a predictor); piz (wavelet + Huffman,
// 32 scanlines). Lossy: dwaa and dwab (DCT over 32 and 256 scanlines; never
// a default). The writers' default, kDefaultExrCompression, is the lossless
// one that measured fastest for a whole frame: none (bench/results/output.md;
// rle is 12% smaller for 1.4x the CPU time, zip and piz 34-49% smaller for
// about 11x, on the default scene's float beauty).
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Dwaa, Dwab };
inline constexpr ExrCompression kDefaultExrCompression = ExrCompression::None;

// none, rle, zips, zip, piz, dwaa, dwab
std::optional<ExrCompression> parseExrCompression(std::string_view name);
std::string_view exrCompressionName(ExrCompression compression);

// How a channel is stored. Float planes written as Half are rounded to the
// nearest half (OpenEXR's conversion); Uint only comes from files read back.
enum class ExrPixelType { Uint, Half, Float };

// The camera that made an image, as OpenEXR's standard attributes
// (ImfStandardAttributes.h) hold it, for compositors. The matrices are in
// Tessera's (glm's) column-vector convention, p' = M * p; the file stores
// them as Imath's row-vector M44f (p' = p * transpose(M)).
//   world_to_camera  world to OpenEXR camera space: left-handed, +x right,
//                    +y up, +z the viewing direction (glTF's view space
//                    with z negated)
//   world_to_ndc     world to homogeneous NDC: after dividing by w, (0, 0)
//                    is the display window's top-left corner and (1, 1) its
//                    bottom-right; z/w is Tessera's reversed-Z depth (1 at
//                    the near plane, 0 at the far plane or infinity)
//   screen_window_*  the display window on the screen plane: camera-space
//                    (x/z, y/z) for a perspective camera (z = 1 plane),
//                    (x, y) in world units for an orthographic one
//   pixel_aspect_ratio  a pixel's width over its height
struct ExrCamera {
  Mat4 world_to_camera{1.0f};
  Mat4 world_to_ndc{1.0f};
  Vec2 screen_window_center{0.0f};
  float screen_window_width = 1.0f;
  float pixel_aspect_ratio = 1.0f;
  friend bool operator==(const ExrCamera&, const ExrCamera&) = default;
};

// Header attributes besides the windows, channels and compression. Every
// file the writers make also holds "tessera/version" ("tessera X.Y.Z").
struct ExrAttributes {
  std::optional<ExrCamera> camera;  // worldToCamera, worldToNDC, screenWindow*, pixelAspectRatio
  // String attributes, in order, e.g. {"tessera/scene", "room.gltf"}; a name
  // given twice keeps the last value.
  std::vector<std::pair<std::string, std::string>> strings;
  friend bool operator==(const ExrAttributes&, const ExrAttributes&) = default;
};

class AtomicFile;  // output/atomic_file.h

// The files of one frame, written but not yet in place, so that a frame
// replaces all of its files or none. A writer given a PendingFiles writes,
// flushes and fsyncs its file under a temporary name next to its target
// and leaves it here instead of renaming it over the target; publish()
// renames them all, in the order they were added. Destroyed unpublished
// (a later write failed), it removes them and every target keeps what it
// held. Writers on several threads may add to one at once.
//
// With When::SyncOnPublish the writers leave their files written but not
// yet synced (their bytes handed to the kernel, the disk writing them), and
// publish() syncs every file before it renames any: the wait for the disk
// then comes in publish(), which a caller can run on another thread while
// it goes on (the CLI renders the next frame of a sequence meanwhile).
class PendingFiles {
 public:
  enum class When { SyncInWriter, SyncOnPublish };
  explicit PendingFiles(When sync = When::SyncInWriter);
  ~PendingFiles();
  PendingFiles(const PendingFiles&) = delete;
  PendingFiles& operator=(const PendingFiles&) = delete;

  // Syncs the files not synced yet (a failure, which names the file, then
  // removes them all and every target keeps what it held), then renames
  // every file into place. A failed rename (which names the file) stops
  // there: the files before it are in place, the rest are removed.
  Status publish();
  size_t size() const;
  When sync() const { return sync_; }

 private:
  friend Status commitOrDefer(AtomicFile&& file, PendingFiles* pending);
  void add(AtomicFile&& file);
  struct Files;
  std::unique_ptr<Files> files_;
  When sync_;
};

// How an EXR is written.
struct ExrWriteOptions {
  ExrCompression compression = kDefaultExrCompression;
  // Threads compressing the file's blocks (the frame's threads); 0: every
  // core. OpenEXR compresses on its own pool, which the writers grow to the
  // largest count asked for; each file keeps 2 x threads blocks in flight.
  int threads = 0;
  ExrAttributes attributes;
  // When set, the finished file waits there to be published with the
  // frame's other files (PendingFiles); otherwise it is put in place at once.
  PendingFiles* pending = nullptr;
};

// One named float channel of width*height values, row 0 at the top, stored
// as `type` (Float or Half).
struct ImageChannel {
  std::string name;  // EXR channel name, e.g. "R", "Z", "N.X", "albedo.R"
  const float* data = nullptr;
  ExrPixelType type = ExrPixelType::Float;
};

// Writes a float EXR. Channels are written in the given order (the EXR
// format itself sorts them by name in the header).
Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels, const ExrWriteOptions& options = {});

// The same for a part of a frame: each channel still holds the whole
// width x height frame, only the pixels of `data_window` are stored, and the
// file's display window is the whole frame (its data window the part). An
// empty window, or one reaching outside the frame, is a usage error.
Status writeExr(const std::filesystem::path& path, int width, int height,
                const std::vector<ImageChannel>& channels, const PixelRect& data_window,
                const ExrWriteOptions& options = {});

// One part of a multi-part EXR: its name (unique in the file), the frame's
// channels and the pixels stored, as writeExr takes them.
struct ExrPartChannels {
  std::string name;
  std::vector<ImageChannel> channels;
};

// Writes one multi-part EXR (scanline parts, one per entry, in order), each
// part with the same size, data window and options (the attributes go in
// every part's header). No parts, a name empty or given twice is a usage
// error.
Status writeExrParts(const std::filesystem::path& path, int width, int height,
                     const std::vector<ExrPartChannels>& parts, const PixelRect& data_window,
                     const ExrWriteOptions& options = {});

// Reading EXRs back (tessera assemble, --skip-existing): every channel's
// pixels exactly as stored.
struct ExrChannelPixels {
  std::string name;
  ExrPixelType type = ExrPixelType::Float;
  // The data window's pixels, row by row: 4 bytes each (2 for Half), in
  // host byte order.
  std::vector<unsigned char> bytes;
};

struct ExrImage {
  PixelRect display_window;  // half-open, in the file's pixel coordinates
  PixelRect data_window;     // the pixels stored
  std::vector<ExrChannelPixels> channels;  // sorted by name, as EXR lists them
  ExrCompression compression = kDefaultExrCompression;
  // The attributes above, where the file has them (the camera only when it
  // holds worldToCamera and worldToNDC; strings: every string attribute but
  // the part's name and type, sorted by name).
  ExrAttributes attributes;
};

// Reads every pixel of a scanline or tiled single-part EXR. A missing,
// unreadable, damaged or truncated file, a multi-part or deep file, or one
// with subsampled channels is an ErrorKind::Scene error (an input file)
// "<file>: <problem>".
Expected<ExrImage> readExr(const std::filesystem::path& path);

// One part of a file read by readExrParts: its name ("" for a single-part
// file) and its pixels.
struct ExrPart {
  std::string name;
  ExrImage image;
};

// Reads every part of a single- or multi-part flat EXR, errors as readExr.
Expected<std::vector<ExrPart>> readExrParts(const std::filesystem::path& path);

// Writes `image` with its windows, channel types, compression and
// attributes, in increasing y like writeExr: float channels written from a
// frame's planes by writeExr, or read back and written again, give the same
// file byte for byte. Channel data that does not match the data window is a
// usage error. `threads` as ExrWriteOptions::threads.
Status writeExrImage(const std::filesystem::path& path, const ExrImage& image, int threads = 0);

// Async-signal-safe: removes the temporary file of every output file this
// process is writing (the writers' all-or-nothing files), for a signal
// handler that must exit at once; a write then in progress fails.
void removeTemporaryOutputFiles() noexcept;

// Tone-mapping operators for display images (SHADING.md "Output"):
//   None      clamp to [0, 1]
//   Neutral   Khronos PBR Neutral: the identity up to 0.76 (its start of
//             compression), then a smooth roll-off toward white that
//             desaturates; the default
//   Reinhard  c / (1 + c) per channel
//   Aces      the fitted ACES filmic curve (Narkowicz 2015) per channel
enum class Tonemap { None, Neutral, Reinhard, Aces };

// none, neutral, reinhard, aces
std::optional<Tonemap> parseTonemap(std::string_view name);
std::string_view tonemapName(Tonemap op);

// How a linear image becomes a display image, per pixel:
//   stored = quantize(srgb(tonemap(linear * 2^exposure)))
// with negatives and NaN taken as 0. EXRs never see these settings.
struct DisplaySettings {
  float exposure = 0.0f;               // stops (finite); see autoExposure in <tessera/output.h>
  Tonemap tonemap = Tonemap::Neutral;  // operator
  int bits = 8;                        // 8 or 16 bits per channel
};

// PNG row filters (PNG specification 9.2): none, sub, up, average, paeth,
// or adaptive (per row the one whose bytes sum smallest as signed values,
// libpng's heuristic).
enum class PngFilter { None, Sub, Up, Average, Paeth, Adaptive };
std::optional<PngFilter> parsePngFilter(std::string_view name);
std::string_view pngFilterName(PngFilter filter);

// How a PNG is encoded; the defaults are the fastest pair measured on
// rendered frames for little size (bench/results/output.md). The pixels do
// not depend on these, and the bytes do not depend on `threads`.
struct PngWriteOptions {
  // Threads converting, filtering and deflating strips of rows (the
  // frame's threads); 0: every core.
  int threads = 0;
  int zlib_level = 1;              // 0 (stored) .. 9
  PngFilter filter = PngFilter::Up;
  // As ExrWriteOptions::pending: publish the file with the frame's others.
  PendingFiles* pending = nullptr;
};

// Writes an sRGB PNG (RGB, 8 or 16 bits, sRGB chunk) of linear RGB planes
// through `display`'s transform. A bad size, a missing plane, a non-finite
// exposure, a bit depth other than 8 or 16, or options out of range is a
// usage error.
Status writePng(const std::filesystem::path& path, int width, int height, const float* r,
                const float* g, const float* b, const DisplaySettings& display = {},
                const PngWriteOptions& options = {});

// sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
float linearToSrgb(float linear);
// Its inverse, for display colours that must come out of writePng unchanged.
float srgbToLinear(float encoded);

}  // namespace tessera

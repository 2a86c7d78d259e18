#include "app/cli_options.h"

#include "app/frames.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>
#include <string_view>

namespace tessera::cli {
namespace {

Error usage(const std::string& message) { return makeError(ErrorKind::Usage, message); }

std::vector<std::string> splitCommas(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = s.find(',', start);
    out.push_back(s.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Expected<int> parseInt(const std::string& option, const std::string& text) {
  int value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end)
    return usage(option + " expects an integer, got '" + text + "'");
  return value;
}

Expected<float> parseFloat(const std::string& option, const std::string& text) {
  try {
    size_t used = 0;
    const float v = std::stof(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    return usage(option + " expects a number, got '" + text + "'");
  }
}

Expected<double> parseDouble(const std::string& option, const std::string& text) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    return usage(option + " expects a number, got '" + text + "'");
  }
}

Expected<Parsed> parseAssemble(const std::vector<std::string>& args) {
  Parsed parsed;
  parsed.command = Command::Assemble;
  AssembleOptions& o = parsed.assemble;
  bool have_output = false;
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      parsed.command = Command::AssembleHelp;
      return parsed;
    }
    if (a == "-o" || a == "--output") {
      if (i + 1 >= args.size()) return usage(a + " expects a value");
      o.output = args[++i];
      have_output = true;
      continue;
    }
    if (a.size() > 1 && a[0] == '-')
      return usage("unknown option '" + a + "'; try 'tessera assemble --help'");
    o.parts.emplace_back(a);
  }
  if (!have_output) return usage("assemble needs an output file: -o FULL.exr");
  if (o.output.extension() != ".exr")
    return usage(o.output.string() + ": the output file must end in .exr");
  if (o.parts.empty()) return usage("assemble needs the part files: PART.exr...");
  return parsed;
}

}  // namespace

std::string assembleHelp() {
  return R"(usage: tessera assemble -o FULL.exr PART.exr...

Joins the EXRs of regions of one frame (tessera render --region) into the
whole frame. The parts must share the display window, the channels and their
types, and tile the display window exactly: no gap, no overlap. The result
is the full render's file, pixel for pixel (data window = display window).

exit codes:
  0 success, 2 the parts do not tile the frame (the message says where),
  3 a part is missing, unreadable or truncated, 4 the output cannot be written
)";
}

std::string mainHelp() {
  return R"(tessera: a tile-based, multithreaded, deferred CPU rasterizer (Phong lighting)

usage:
  tessera render SCENE.gltf|SCENE.glb -o OUT.exr [options]   render a frame
  tessera render SCENE.gltf --frames 1-100 -o out/beauty.####.exr   a sequence
  tessera render --help                                      options of render
  tessera assemble -o FULL.exr PART.exr...                   join --region parts
  tessera --help | --version

exit codes:
  0 success, 2 usage error, 3 scene error, 4 output error, 5 resource limit,
  130 stopped by SIGINT, 143 stopped by SIGTERM (1: an internal error, a bug
  worth reporting)
)";
}

std::string renderHelp() {
  return R"(usage: tessera render SCENE.gltf|SCENE.glb -o OUT.exr [options]

output:
  -o, --output OUT.exr     linear float OpenEXR: R,G,B,A plus the AOVs asked for
  --png OUT.png            sRGB display image of the beauty: beauty * 2^E, tone
                           mapped, sRGB encoded (the EXR stays linear)
  --exposure E|auto        E in stops (default 0); auto maps the log-average
                           luminance of the covered pixels to 0.18 (the value
                           chosen is printed and in the stats)
  --tonemap none|neutral|reinhard|aces
                           PNG tone mapping (default neutral: Khronos PBR
                           Neutral, unchanged below 0.76, rolls off brighter
                           values toward white); none clips at 1; reinhard
                           c/(1+c); aces the fitted ACES filmic curve
  --png-bits 8|16          PNG bits per channel (default 8)
  --exr-compression none|rle|zips|zip|piz|dwaa|dwab
                           EXR compression (default none: the fastest lossless
                           one measured; rle, zip and piz make smaller files,
                           slower; dwaa and dwab are lossy)
  --half                   store colour (R,G,B,A, albedo) and normals as half
                           floats; Z, P and lightcount stay 32-bit float
  --exr-layout files|parts|layers
                           several variants: one EXR per variant with the AOVs
                           (files, default: OUT.<variant>.exr), one multi-part
                           EXR with a part per variant and per AOV (parts), or
                           one EXR with <variant>.R,G,B,A channels and the AOVs
                           once (layers); parts and layers write OUT.exr
  --aov LIST               comma list of z,normal,position,albedo,lightcount (EXR
                           channels Z, N.X/N.Y/N.Z, P.X/P.Y/P.Z, albedo.R/G/B,
                           lightcount.Y)
  --stats STATS.json       counts and stage timings as JSON
  --quiet                  no progress on stderr

image and threads:
  --width W, --height H    image size (default 1920x1080; one alone follows the
                           camera's aspect ratio)
  --threads N              worker threads (default: every core)
  --tile S                 raster tile size in pixels, 8..1024 (default 64)

shading (see SHADING.md):
  --shading LIST           comma list of phong,gouraud,flat,toon (default phong);
                           several variants rasterize once and write
                           OUT.<variant>.exr (and .png) each
  --specular phong|blinn   specular model (default phong)
  --blinn-scale K          Blinn-Phong exponent = K * shininess (default 4)
  --ambient seed|gl        per-light ambient unattenuated (seed, default) or
                           attenuated like fixed-function OpenGL (gl)
  --toon-bands N           toon diffuse levels (default 4)
  --outline-width N        toon outline width in pixels, 0 for none (default 1)
  --outline-depth T        outline where view depth jumps by more than T (relative,
                           default 0.05)
  --outline-normal C       outline where neighbouring normals' dot product < C
                           (default 0.5)

lighting (see README "Choosing a culling mode"):
  --culling none|tiles|clusters
                           per-tile light lists: none evaluates every light at
                           every pixel; tiles (default) keeps the lights whose
                           bound meets the tile's depth range; clusters also
                           skips lights between the tile's surfaces
  --lighting-tile S        lighting tile side, 4..32 pixels (default 16)
  --heatmap FILE.png       colour-mapped picture of the lights evaluated per pixel

scene:
  --scene N                render scene N of the file (default: its default scene)
  --camera INDEX|NAME      view through the file's camera of that glTF index or
                           name (default: the first camera node), or "default":
                           SCENES.md's framing even when the file has cameras
  --fov DEGREES            vertical field of view of the default camera (45)
  --look-from X,Y,Z        the default camera's eye (world space)
  --look-at X,Y,Z          the point the default camera looks at (default: the
                           centre of the scene's bounding box)
  --no-default-lights      do not add the default light rig to a scene without lights
  --allow-path DIR         let buffer and image URIs name files under DIR too
                           (by default only the scene's folder and below)

sequences:
  --frames SPEC            render these frames: 7, 1-100, 1-100x2 (every 2nd),
                           1,5,10-20, negative frames too (-5, -10--1); in order
  --fps F                  frames per second (default 24): frame N is rendered at
                           time N / F seconds
  --time SEC               render one frame at this time (instead of --frames;
                           default: time 0)
  --animation NAME|INDEX|all
                           the animations that play (default all, together)
  --skip-existing          do not render a frame whose outputs exist and whose EXRs
                           read back complete (a truncated one is rendered again)
  --continue-on-error      render the remaining frames after a failed one; the exit
                           code is then the first failure's, and the message names
                           the failed frames
  --region X0,Y0,X1,Y1     render only this part of the frame (pixels, half-open,
                           full-frame coordinates): the EXR's data window is the
                           region, its display window the whole frame; its pixels
                           equal a full render's. Join parts with tessera assemble
  --stats-jsonl FILE|-     one JSON line per frame (frame, time, status, outputs,
                           the --stats object); "-" for stdout
  Output patterns: a run of '#' (out/beauty.####.exr) or %04d / %d is the
  frame number, zero padded to that many characters (a longer number is never
  cut; -5 is -005). More than one frame needs a pattern in every output (-o,
  --png, --stats, --heatmap). Each frame of a sequence prints one line on
  stderr (unless --quiet).

limits:
  --memory-budget MB       refuse (exit 5) a scene or frame needing more memory
                           (default: half of the physical memory)

exit codes:
  0 success, 2 usage error, 3 scene error, 4 output error, 5 resource limit,
  130 stopped by SIGINT, 143 stopped by SIGTERM (1: an internal error, a bug
  worth reporting). SIGINT or SIGTERM stops the render at the next stage
  boundary, removes the temporary files and keeps the frames already written;
  a second signal exits at once (temporary files still removed).
  Messages are one line on stderr naming the file. Outputs are written to a
  temporary file and renamed into place: a failure leaves no partial file.
)";
}

std::filesystem::path variantPath(const std::filesystem::path& path, std::string_view variant) {
  std::filesystem::path out = path;
  const std::string ext = path.extension().string();
  // Appended piecewise: GCC 12's -Wrestrict misfires on a chain of operator+.
  std::string extension = ".";
  extension += variant;
  extension += ext;
  out.replace_extension(extension);
  return out;
}

Expected<Parsed> parseCommandLine(const std::vector<std::string>& args) {
  Parsed parsed;
  if (args.empty()) return usage("no command given; try 'tessera --help'");
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") return parsed;
  if (args[0] == "--version") {
    parsed.command = Command::Version;
    return parsed;
  }
  if (args[0] == "assemble") return parseAssemble(args);
  if (args[0] != "render") return usage("unknown command '" + args[0] + "'; try 'tessera --help'");
  parsed.command = Command::Render;
  RenderOptions& o = parsed.render;
  RenderSettings& s = o.settings;
  bool have_output = false;

  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      parsed.command = Command::RenderHelp;
      return parsed;
    }
    if (a == "--quiet") {
      o.quiet = true;
      continue;
    }
    if (a == "--no-default-lights") {
      s.default_lights = false;
      continue;
    }
    if (a == "--skip-existing") {
      o.skip_existing = true;
      continue;
    }
    if (a == "--continue-on-error") {
      o.continue_on_error = true;
      continue;
    }
    if (a == "--half") {
      o.exr_options.half = true;
      continue;
    }
    if (a.size() > 1 && a[0] == '-') {
      static const std::vector<std::string> kValued = {
          "-o", "--output", "--png", "--width", "--height", "--threads", "--tile",
          "--shading", "--specular", "--blinn-scale", "--ambient", "--aov", "--exposure",
          "--stats", "--toon-bands", "--outline-width", "--scene", "--allow-path",
          "--memory-budget", "--culling", "--lighting-tile", "--heatmap", "--outline-depth",
          "--outline-normal", "--camera", "--fov", "--look-from", "--look-at", "--tonemap",
          "--png-bits", "--frames", "--fps", "--time", "--stats-jsonl", "--region", "--animation",
          "--exr-compression", "--exr-layout"};
      bool known = false;
      for (const std::string& k : kValued) known = known || k == a;
      if (!known) return usage("unknown option '" + a + "'; try 'tessera render --help'");
      if (i + 1 >= args.size()) return usage(a + " expects a value");
      const std::string& v = args[++i];
      if (a == "-o" || a == "--output") {
        o.exr = v;
        have_output = true;
      } else if (a == "--png") {
        o.png = v;
      } else if (a == "--frames") {
        Expected<std::vector<int>> frames = parseFrameSpec(v);
        if (!frames) return frames.error();
        o.frames = std::move(*frames);
      } else if (a == "--fps") {
        Expected<double> f = parseDouble(a, v);
        if (!f) return f.error();
        if (!(*f > 0.0)) return usage("--fps must be positive, got '" + v + "'");
        o.fps = *f;
      } else if (a == "--time") {
        Expected<double> t = parseDouble(a, v);
        if (!t) return t.error();
        o.time = *t;
      } else if (a == "--animation") {
        Expected<AnimationSelection> which = parseAnimationSelection(v);
        if (!which) return usage(which.error().message);
        s.animation = std::move(*which);
      } else if (a == "--region") {
        const std::vector<std::string> parts = splitCommas(v);
        int r[4] = {0, 0, 0, 0};
        bool good = parts.size() == 4;
        for (size_t k = 0; good && k < 4; ++k) {
          Expected<int> n = parseInt(a, parts[k]);
          good = n.ok() && *n >= 0;
          if (good) r[k] = *n;
        }
        if (!good || r[2] <= r[0] || r[3] <= r[1])
          return usage("--region expects X0,Y0,X1,Y1 (pixels, 0 <= X0 < X1, 0 <= Y0 < Y1), got '" +
                       v + "'");
        s.region = PixelRect{r[0], r[1], r[2], r[3]};
      } else if (a == "--stats-jsonl") {
        if (v.empty()) return usage("--stats-jsonl expects a file or -");
        o.stats_jsonl = v;
      } else if (a == "--stats") {
        o.stats = v;
      } else if (a == "--heatmap") {
        o.heatmap = v;
      } else if (a == "--culling") {
        std::optional<CullingMode> mode = parseCulling(v);
        if (!mode) return usage("unknown culling mode '" + v + "' (expected none, tiles or clusters)");
        s.culling = *mode;
      } else if (a == "--lighting-tile") {
        Expected<int> n = parseInt(a, v);
        if (!n) return n.error();
        s.lighting_tile = *n;
      } else if (a == "--outline-depth" || a == "--outline-normal") {
        Expected<float> f = parseFloat(a, v);
        if (!f) return f.error();
        if (a == "--outline-depth") s.shading.toon.depth_threshold = *f;
        if (a == "--outline-normal") s.shading.toon.normal_threshold = *f;
      } else if (a == "--camera") {
        if (v.empty()) return usage("--camera expects a camera index or name");
        if (v == "default") {
          s.default_camera = true;
        } else {
          o.camera = v;
        }
      } else if (a == "--fov") {
        Expected<float> f = parseFloat(a, v);
        if (!f) return f.error();
        if (!(*f > 0.0f && *f < 180.0f))
          return usage("--fov expects degrees between 0 and 180, got '" + v + "'");
        s.fov = *f * kPi / 180.0f;
      } else if (a == "--look-from" || a == "--look-at") {
        const std::vector<std::string> parts = splitCommas(v);
        Vec3 p(0.0f);
        if (parts.size() != 3) return usage(a + " expects X,Y,Z, got '" + v + "'");
        for (int k = 0; k < 3; ++k) {
          Expected<float> f = parseFloat(a, parts[size_t(k)]);
          if (!f) return usage(a + " expects X,Y,Z (three numbers), got '" + v + "'");
          p[k] = *f;
        }
        (a == "--look-from" ? s.look_from : s.look_at) = p;
      } else if (a == "--allow-path") {
        std::error_code ec;
        if (v.empty() || !std::filesystem::is_directory(v, ec))
          return usage("--allow-path " + v + ": not a folder");
        o.allow_paths.emplace_back(v);
      } else if (a == "--memory-budget") {
        uint64_t mb = 0;
        const char* end = v.data() + v.size();
        auto [ptr, ec] = std::from_chars(v.data(), end, mb);
        // 2^44 MB is 16 EiB: anything above overflows bytes.
        if (ec != std::errc() || ptr != end || mb == 0 || mb >= (uint64_t{1} << 44))
          return usage("--memory-budget expects a size in MB >= 1, got '" + v + "'");
        o.settings.memory_budget = mb << 20;
      } else if (a == "--width" || a == "--height" || a == "--threads" || a == "--tile" ||
                 a == "--toon-bands" || a == "--outline-width" || a == "--scene") {
        Expected<int> n = parseInt(a, v);
        if (!n) return n.error();
        if (a == "--width") s.width = *n;
        if (a == "--height") s.height = *n;
        if (a == "--threads") s.threads = *n;
        if (a == "--tile") s.tile_size = *n;
        if (a == "--toon-bands") s.shading.toon.bands = *n;
        if (a == "--outline-width") s.shading.toon.outline_width = *n;
        if (a == "--scene") {
          if (*n < 0) return usage("--scene expects a scene index >= 0");
          o.scene_index = *n;
        }
        if ((a == "--width" || a == "--height") && *n <= 0)
          return usage(a + " must be positive, got " + v);
        if (a == "--threads" && *n <= 0) return usage("--threads must be positive, got " + v);
      } else if (a == "--exposure" && v == "auto") {
        o.auto_exposure = true;
      } else if (a == "--blinn-scale" || a == "--exposure") {
        Expected<float> f = parseFloat(a, v);
        if (!f && a == "--exposure")
          return usage("--exposure expects a number or auto, got '" + v + "'");
        if (!f) return f.error();
        if (a == "--blinn-scale") s.shading.blinn_scale = *f;
        if (a == "--exposure") {
          o.display.exposure = *f;
          o.auto_exposure = false;
        }
      } else if (a == "--tonemap") {
        std::optional<Tonemap> op = parseTonemap(v);
        if (!op)
          return usage("unknown tone-mapping operator '" + v +
                       "' (expected none, neutral, reinhard or aces)");
        o.display.tonemap = *op;
      } else if (a == "--exr-compression") {
        std::optional<ExrCompression> c = parseExrCompression(v);
        if (!c)
          return usage("--exr-compression expects none, rle, zips, zip, piz, dwaa or dwab, got '" +
                       v + "'");
        o.exr_options.exr.compression = *c;
      } else if (a == "--exr-layout") {
        std::optional<ExrLayout> layout = parseExrLayout(v);
        if (!layout) return usage("--exr-layout expects files, parts or layers, got '" + v + "'");
        o.exr_layout = *layout;
      } else if (a == "--png-bits") {
        if (v != "8" && v != "16") return usage("--png-bits expects 8 or 16, got '" + v + "'");
        o.display.bits = v == "8" ? 8 : 16;
      } else if (a == "--shading") {
        s.variants.clear();
        for (const std::string& name : splitCommas(v)) {
          std::optional<ShadingVariant> var = parseVariant(name);
          if (!var)
            return usage("unknown shading variant '" + name +
                         "' (expected phong, gouraud, flat or toon)");
          for (ShadingVariant existing : s.variants) {
            if (existing == *var) return usage("shading variant '" + name + "' given twice");
          }
          s.variants.push_back(*var);
        }
      } else if (a == "--specular") {
        if (v == "phong") {
          s.shading.specular = SpecularModel::Phong;
        } else if (v == "blinn") {
          s.shading.specular = SpecularModel::BlinnPhong;
        } else {
          return usage("unknown specular model '" + v + "' (expected phong or blinn)");
        }
      } else if (a == "--ambient") {
        if (v == "seed") {
          s.shading.ambient = AmbientMode::Seed;
        } else if (v == "gl") {
          s.shading.ambient = AmbientMode::OpenGL;
        } else {
          return usage("unknown ambient mode '" + v + "' (expected seed or gl)");
        }
      } else if (a == "--aov") {
        o.aovs.clear();
        for (const std::string& name : splitCommas(v)) {
          std::optional<Aov> aov = parseAov(name);
          if (!aov)
            return usage("unknown AOV '" + name +
                         "' (expected z, normal, position, albedo or lightcount)");
          o.aovs.push_back(*aov);
        }
      }
      continue;
    }
    if (!o.scene.empty()) return usage("more than one scene given: '" + a + "'");
    o.scene = a;
  }
  if (o.scene.empty()) return usage("render needs a scene file; try 'tessera render --help'");
  if (!have_output) return usage("render needs an output file: -o OUT.exr");
  if (o.exr.extension() != ".exr")
    return usage(o.exr.string() + ": the output file must end in .exr");
  if (o.heatmap && o.heatmap->extension() != ".png")
    return usage(o.heatmap->string() + ": the --heatmap file must end in .png");
  for (Aov aov : o.aovs) s.light_count = s.light_count || aov == Aov::LightCount;
  if (o.heatmap) s.light_count = true;
  if (o.png && o.png->extension() != ".png")
    return usage(o.png->string() + ": the --png file must end in .png");

  if (s.region && (o.png || o.heatmap))
    return usage("--region writes the EXR only (an EXR's data window holds the region); "
                 "leave out --png and --heatmap, or make them from the assembled frame");

  // Frame patterns: needed by every output when several frames are
  // rendered, refused without --frames (nothing would name the frame).
  if (o.time && o.frames) return usage("--time and --frames exclude each other");
  const bool several = o.frames && o.frames->size() > 1;
  std::vector<std::pair<const char*, std::filesystem::path>> outputs = {{"-o", o.exr}};
  if (o.png) outputs.emplace_back("--png", *o.png);
  if (o.stats) outputs.emplace_back("--stats", *o.stats);
  if (o.heatmap) outputs.emplace_back("--heatmap", *o.heatmap);
  for (const auto& [flag, out] : outputs) {
    if (Status st = checkFramePattern(out); !st) return st.error();
    const bool pattern = hasFramePattern(out);
    if (several && !pattern)
      return usage(std::string(flag) + " " + out.string() + ": " +
                   std::to_string(o.frames->size()) +
                   " frames need a frame pattern in the file name (e.g. beauty.####.exr)");
    if (pattern && !o.frames)
      return usage(std::string(flag) + " " + out.string() +
                   ": a frame pattern needs --frames (e.g. --frames 1-24)");
  }
  return parsed;
}

}  // namespace tessera::cli

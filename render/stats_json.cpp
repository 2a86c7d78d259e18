#include <tessera/stats.h>

#include <sys/resource.h>

#include <cstdio>

#include <nlohmann/json.hpp>


namespace tessera {
namespace {

// The process's peak resident memory so far (getrusage's ru_maxrss, KiB on
// Linux), in MiB.
double peakRssMb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return double(usage.ru_maxrss) / 1024.0;
}

}  // namespace

std::string statsJson(const RenderStats& s, const StageTimings& t,
                      const std::string& scene_path, const DisplayStats* display) {
  nlohmann::ordered_json j;
  j["scene"] = scene_path;
  j["width"] = s.width;
  j["height"] = s.height;
  j["threads"] = s.threads;
  j["tile_size"] = s.tile_size;
  j["triangles_in"] = s.triangles_in;
  j["triangles_drawn"] = s.triangles_drawn;
  j["triangles_invalid"] = s.triangles_invalid;
  j["triangles_culled"] = s.triangles_culled;
  j["triangles_degenerate"] = s.triangles_degenerate;
  j["triangles_outside"] = s.triangles_outside;
  j["triangles_clipped"] = s.triangles_clipped;
  j["lights"] = s.lights;
  j["lighting_kernel"] = s.kernel;
  j["light_pixel_evaluations"] = s.light_pixel_evaluations;
  j["lights_per_pixel"] = s.lights_per_pixel;
  j["alloc_bytes"] = s.alloc_bytes;  // large buffers allocated by the frame (0 when reused)
  j["timings_ms"] = {{"load", t.load},
                     {"gbuffer", s.gbuffer_ms},
                     {"lighting", s.lighting_ms},
                     {"post", s.post_ms},
                     {"write", t.write},
                     {"write_exr", t.write_exr},
                     {"write_png", t.write_png},
                     {"alloc", s.alloc_ms},
                     {"total", t.total}};
  j["gbuffer_detail_ms"] = {{"vertex", s.vertex_ms}, {"bin", s.bin_ms}, {"raster", s.raster_ms}};
  j["lighting_detail_ms"] = {{"culling", s.culling_ms}};
  j["peak_rss_mb"] = peakRssMb();
  if (display) {
    j["display"] = {{"exposure", display->exposure},
                    {"exposure_mode", display->auto_exposure ? "auto" : "fixed"},
                    {"tonemap", display->tonemap},
                    {"png_bits", display->png_bits}};
  }
  return j.dump(2) + "\n";
}

}  // namespace tessera

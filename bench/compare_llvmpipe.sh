#!/usr/bin/env bash
# Tessera against Mesa's llvmpipe, side by side in one run (issue 13's
# yardstick; results in bench/results/llvmpipe.md):
#
#   (a) the README's render command, whole process:
#         tessera render assets/default/room.gltf -o out/room.exr --png out/room.png
#       against tessera_llvmpipe doing the same job (load, render, EXR + PNG)
#   (b) the CLI's G-buffer pass (--stats timings_ms.gbuffer) on the
#       240,000-triangle sphere field at 1920x1080, two threads, against
#       llvmpipe's warm G-buffer pass of the same scene (LP_NUM_THREADS=2)
#   (c) the same pass in the steady frames of a CLI sequence (--frames 1-6,
#       frames 2-6 of each run) against llvmpipe's warm pass of (b)
#
# The two commands of each part run in turn (A B A B ...) so that a drift
# in the machine's speed hits both; every figure is a median, and the ratio
# is the median of the runs' pairwise ratios. Also checks that the two
# renderers made the same frames, beauty and G-buffer (tessera_exr_diff).
#
#   bench/compare_llvmpipe.sh [--build DIR] [--out DIR] [--runs N] [--frames N]
#
# --build: the build folder (default build), with build/app/tessera and
# build/bench/llvmpipe/tessera_llvmpipe; --out: the scratch folder (default
# out/llvmpipe); --runs: pairs per part (default 10); --frames: warm
# frames per llvmpipe run in (b) (default 5). Needs python3.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build out=out/llvmpipe runs=10 frames=5
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    *) echo "usage: bench/compare_llvmpipe.sh [--build DIR] [--out DIR] [--runs N] [--frames N]" >&2; exit 2 ;;
  esac
done
for exe in "$build/app/tessera" "$build/bench/llvmpipe/tessera_llvmpipe" "$build/bench/llvmpipe/tessera_exr_diff"; do
  [ -x "$exe" ] || { echo "compare_llvmpipe.sh: $exe is not built" >&2; exit 2; }
done
mkdir -p out "$out"
python3 bench/scenes/make_sphere_field.py "$out/field.gltf" >/dev/null

export LIBGL_ALWAYS_SOFTWARE=1 GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=2
exec python3 - "$build" "$out" "$runs" "$frames" <<'PY'
import json, os, platform, statistics, subprocess, sys, time

build, out, runs, frames = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
tessera = os.path.join(build, "app", "tessera")
llvmpipe = os.path.join(build, "bench", "llvmpipe", "tessera_llvmpipe")
exr_diff = os.path.join(build, "bench", "llvmpipe", "tessera_exr_diff")


def timed(cmd):
    """Wall, user + system seconds and peak RSS (MiB) of one whole process."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        sys.exit("compare_llvmpipe.sh: %s failed (%d): %s" % (" ".join(cmd), p.returncode, err.decode()))
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def pairs(a, b, n, after_a=None, after_b=None):
    """n runs of a and b in turn, after one warm-up of each: lists of results."""
    timed(a), timed(b)
    ra, rb = [], []
    for _ in range(n):
        ra.append(timed(a) + ((after_a() ,) if after_a else ()))
        rb.append(timed(b) + ((after_b() ,) if after_b else ()))
    return ra, rb


def stats(path):
    with open(path) as f:
        return json.load(f)["timings_ms"]


def med(v):
    return statistics.median(v)


def row(name, v, unit, scale=1.0):
    return "| %s | %.3g | %.3g | %.3g |" % (name, med(v) * scale, min(v) * scale, max(v) * scale)


def load():
    return "%.2f %.2f %.2f" % os.getloadavg()


print("## %s UTC, %d cores (%s), load average at the start %s" % (
    time.strftime("%Y-%m-%d %H:%M", time.gmtime()), os.cpu_count(), platform.processor() or
    platform.machine(), load()))
print()

# (a) The README command, whole process.
a = [tessera, "render", "assets/default/room.gltf", "-o", "out/room.exr", "--png", "out/room.png"]
b = [llvmpipe, "assets/default/room.gltf", "-o", out + "/room_llvmpipe.exr", "--png",
     out + "/room_llvmpipe.png"]
ra, rb = pairs(a, b, runs)
ratio = [y[0] / x[0] for x, y in zip(ra, rb)]
print("### (a) The README render command, whole process (%d pairs, seconds)" % runs)
print()
print("    A: " + " ".join(a))
print("    B: " + " ".join(b))
print()
print("| | median | min | max |")
print("| --- | --- | --- | --- |")
print(row("Tessera wall s", [x[0] for x in ra], "s"))
print(row("llvmpipe wall s", [y[0] for y in rb], "s"))
print(row("Tessera user+sys s", [x[1] for x in ra], "s"))
print(row("llvmpipe user+sys s", [y[1] for y in rb], "s"))
print(row("Tessera peak MiB", [x[2] for x in ra], "MiB"))
print(row("llvmpipe peak MiB", [y[2] for y in rb], "MiB"))
print(row("**llvmpipe / Tessera wall**", ratio, "x"))
print(row("llvmpipe / Tessera user+sys", [y[1] / x[1] for x, y in zip(ra, rb)], "x"))
print()
print("Target: Tessera >= 6x faster and <= 0.3 s: %s (%.2fx, %.3f s)" % (
    "met" if med(ratio) >= 6 and med([x[0] for x in ra]) <= 0.3 else "NOT met", med(ratio),
    med([x[0] for x in ra])))
print()

# Where each one's time goes on the room: one more run of each with --stats.
subprocess.run(a + ["--stats", out + "/room_tessera.json", "--quiet"], check=True,
               stdout=subprocess.DEVNULL)
subprocess.run(b + ["--frames", str(frames), "--stats", out + "/room_llvmpipe.json", "--quiet"],
               check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
tt, lt = stats(out + "/room_tessera.json"), stats(out + "/room_llvmpipe.json")
print("Where the time goes, one run of each with --stats (ms; llvmpipe with --frames %d):" % frames)
print()
print("| Tessera | ms | llvmpipe | ms |")
print("| --- | --- | --- | --- |")
left = [(k, tt[k]) for k in ("load", "alloc", "gbuffer", "lighting", "post", "write", "write_exr",
                              "write_png", "total") if k in tt]
right = [(k, lt[k]) for k in ("load", "context", "compile", "upload", "targets", "first_gbuffer",
                              "first_lighting", "warm_gbuffer", "warm_lighting", "readback",
                              "write_exr", "write_png", "total")]
for i in range(max(len(left), len(right))):
    l = left[i] if i < len(left) else ("", None)
    r = right[i] if i < len(right) else ("", None)
    fmt = lambda v: "" if v is None else "%.1f" % v
    print("| %s | %s | %s | %s |" % (l[0], fmt(l[1]), r[0], fmt(r[1])))
print()

# (b) The G-buffer pass of the sphere field.
field = out + "/field.gltf"
ts, ls = out + "/field_tessera.json", out + "/field_llvmpipe.json"
a = [tessera, "render", field, "-o", out + "/field.exr", "--threads", "2", "--stats", ts, "--quiet"]
b = [llvmpipe, field, "-o", out + "/field_llvmpipe.exr", "--frames", str(frames), "--threads", "2",
     "--stats", ls, "--quiet"]
ra, rb = pairs(a, b, runs, lambda: stats(ts), lambda: stats(ls))
tg = [x[3]["gbuffer"] for x in ra]
lw = [y[3]["warm_gbuffer"] for y in rb]
lf = [y[3]["first_gbuffer"] for y in rb]
ratio = [l / t for t, l in zip(tg, lw)]
print("### (b) G-buffer pass, 240,000-triangle sphere field, 1920x1080, 2 threads (%d pairs, ms)" % runs)
print()
print("    A: " + " ".join(a))
print("    B: " + " ".join(b))
print()
print("| | median | min | max |")
print("| --- | --- | --- | --- |")
print(row("Tessera CLI `timings_ms.gbuffer`", tg, "ms"))
print(row("Tessera CLI `timings_ms.lighting`", [x[3]["lighting"] for x in ra], "ms"))
print(row("Tessera CLI `timings_ms.total`", [x[3]["total"] for x in ra], "ms"))
print(row("llvmpipe warm G-buffer (median of %d frames per run)" % frames, lw, "ms"))
print(row("llvmpipe first-frame G-buffer", lf, "ms"))
print(row("llvmpipe warm lighting", [y[3]["warm_lighting"] for y in rb], "ms"))
print(row("**llvmpipe warm / Tessera CLI G-buffer**", ratio, "x"))
print()
print("Target: >= 3x: %s (%.2fx)" % ("met" if med(ratio) >= 3 else "NOT met", med(ratio)))
print()

# (c) The steady frames of a sequence: no first touches, but each frame's
# files are synced while the next renders (docs/output.md).
seq = [tessera, "render", field, "-o", out + "/seq.####.exr", "--frames", "1-6", "--threads", "2",
       "--stats", out + "/seq.####.json", "--quiet"]
steady = []
for _ in range(max(1, runs // 3)):
    timed(seq)
    steady += [stats(out + "/seq.%04d.json" % f)["gbuffer"] for f in range(2, 7)]
print("### (c) G-buffer pass, the same field, steady frames of a CLI sequence (%d frames, ms)" %
      len(steady))
print()
print("    " + " ".join(seq))
print()
print("| | median | min | max |")
print("| --- | --- | --- | --- |")
print(row("Tessera CLI `timings_ms.gbuffer`, frames 2-6", steady, "ms"))
print(row("llvmpipe warm G-buffer, from (b)", lw, "ms"))
print()
print("llvmpipe warm / Tessera steady: %.2fx" % (med(lw) / med(steady)))
print()

# The same frames: Tessera's beauty and G-buffer planes against llvmpipe's.
print("### Same frame? tessera_exr_diff Tessera llvmpipe, with --aov z,normal,position,albedo")
print()
aov = ["--aov", "z,normal,position,albedo"]
for name, scene in (("room", "assets/default/room.gltf"), ("field", field)):
    x, y = out + "/" + name + "_aov.exr", out + "/" + name + "_aov_llvmpipe.exr"
    subprocess.run([tessera, "render", scene, "-o", x, "--quiet"] + aov, check=True)
    subprocess.run([llvmpipe, scene, "-o", y, "--quiet"] + aov, check=True, stderr=subprocess.DEVNULL)
    d = subprocess.run([exr_diff, x, y], check=True, capture_output=True, text=True).stdout
    print("%s:" % name)
    print()
    print("\n".join("    " + line for line in d.strip().splitlines()))
    print()
print("Load average at the end: %s" % load())
PY

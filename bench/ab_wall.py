#!/usr/bin/env python3
"""Whole-process wall time of two (or more) commands, run in turn.

    python3 bench/ab_wall.py N NAME_A "COMMAND A" NAME_B "COMMAND B" [...]

Runs each command once to warm the page cache, then N rounds of A B ...,
so that a drift in the machine's speed hits every command alike; prints
each command's median, min and max, and the median of the per-round ratios
A / B. Exits with the failing command's stderr if one fails.
"""
import statistics
import subprocess
import sys
import time


def main() -> None:
    if len(sys.argv) < 6 or len(sys.argv) % 2 != 0:
        sys.exit(__doc__)
    rounds = int(sys.argv[1])
    commands = list(zip(sys.argv[2::2], sys.argv[3::2]))
    walls = {name: [] for name, _ in commands}
    for _, command in commands:
        subprocess.run(command, shell=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(rounds):
        for name, command in commands:
            t0 = time.perf_counter()
            done = subprocess.run(command, shell=True, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE)
            wall = time.perf_counter() - t0
            if done.returncode != 0:
                sys.exit(f"{name} failed ({done.returncode}): {done.stderr.decode()}")
            walls[name].append(wall)
    for name, _ in commands:
        w = walls[name]
        print(f"{name}: median {statistics.median(w):.3f} s, min {min(w):.3f}, max {max(w):.3f}"
              f" ({rounds} runs)")
    a, b = commands[0][0], commands[1][0]
    ratios = [x / y for x, y in zip(walls[a], walls[b])]
    print(f"{a} / {b}: median of the per-round ratios {statistics.median(ratios):.2f}")


if __name__ == "__main__":
    main()

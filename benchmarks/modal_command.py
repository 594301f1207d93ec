"""What a user waits for a modal-model command: the whole process of
``chiral-plates steady --model modal --mesh MESH --delta-prime 0.2 --json`` with a warm
cache, and ``chiral-plates --help``, each the median of ``--repeats`` runs, against the
floor no command can beat in the same run: the interpreter importing numpy and
scipy.integrate (the orbit solver's DOP853). One JSON line last.

    python benchmarks/modal_command.py [--mesh paper] [--repeats 3]
"""
import argparse
import json
import statistics
import subprocess
import sys
import time


def wall_s(argv: list[str], repeats: int) -> float:
    """Median wall time (s) of running ``argv`` to completion."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="paper")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    steady = [sys.executable, "-m", "studies", "steady", "--model", "modal", "--mesh", args.mesh,
              "--delta-prime", "0.2", "--json"]
    subprocess.run(steady, check=True, stdout=subprocess.DEVNULL)      # warm the cache
    floor = wall_s([sys.executable, "-c", "import numpy, scipy.integrate"], args.repeats)
    steady_s = wall_s(steady, args.repeats)
    help_s = wall_s([sys.executable, "-m", "studies", "--help"], args.repeats)
    bare = wall_s([sys.executable, "-c", "pass"], args.repeats)
    print(json.dumps({"benchmark": "modal_command", "mesh": args.mesh,
                      "steady_modal_s": round(steady_s, 3), "help_s": round(help_s, 3),
                      "import_floor_s": round(floor, 3), "interpreter_s": round(bare, 3),
                      "steady_over_floor": round(steady_s / floor, 2)}))


if __name__ == "__main__":
    main()

"""Step-map benchmark: compiled path vs the scipy baseline, in one run (by hand).

    python benchmarks/bench_stepmap.py [--repeats 30] [--lambdify]

The same as ``passivewalk bench``; prints the table and then the JSON object.
"""

import argparse
import json

from passivewalk.jobs.bench import run_bench

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--lambdify", action="store_true")
    args = ap.parse_args()
    print(json.dumps(run_bench(repeats=args.repeats, lambdify=args.lambdify), indent=1))

"""Steps a second of Gymnasium's SyncVectorEnv of single environments against the native
vector environment, both made by ``gymnasium.make_vec``, side by side in one run: the same
actions (drawn beforehand, none sampled in the loop), the same info keys.

    python python/benchmarks/vector_env.py [--seconds 1.0] [--repeats 3] [--threads N]

Prints a Markdown table: N, the native environment's threads, environment steps a second of
each (N for each call of ``step``), and their ratio; each figure the median of the repeats,
which alternate between the two.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import gymnasium
import numpy as np

import islands  # noqa: F401  (registers the environment)

ID = "islands/BoxPushing-v0"
#: The numbers of environments measured. [default]
SIZES = (1, 2, 4, 8, 16, 32, 64, 128, 256)
#: Distinct action arrays cycled through. [default]
ACTIONS = 64


def rate(env, actions, seconds):
    """Environment steps a second over about ``seconds`` of stepping."""
    env.reset(seed=1)
    n, steps, start = actions.shape[1], 0, time.perf_counter()
    while True:
        for a in actions:
            env.step(a)
        steps += len(actions)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps * n / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.0, help="per measurement")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=None, help="the native one's (default: one a core)")
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores; gymnasium {gymnasium.__version__}, islands {islands.__version__}\n")
    print("| N | threads | SyncVectorEnv, steps/s | native, steps/s | ratio |")
    print("|---|---|---|---|---|")
    for n in SIZES:
        actions = np.random.default_rng(n).integers(-10, 11, size=(ACTIONS, n, 2))
        sync = gymnasium.make_vec(ID, num_envs=n, vectorization_mode="sync")
        native = gymnasium.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", threads=args.threads)
        keys = [set(env.step(actions[0])[4]) for env in (sync, native) if env.reset(seed=1)]
        assert keys[0] == keys[1], keys
        rates = {"sync": [], "native": []}
        for _ in range(args.repeats):
            rates["sync"].append(rate(sync, actions, args.seconds))
            rates["native"].append(rate(native, actions, args.seconds))
        s, v = (statistics.median(rates[k]) for k in ("sync", "native"))
        print(f"| {n} | {native.threads} | {s:,.0f} | {v:,.0f} | {v / s:.0f} |", flush=True)


if __name__ == "__main__":
    main()

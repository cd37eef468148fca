#!/usr/bin/env python3
"""Projects the wall time and efficiency of an experiment over R MPI ranks from the recorded
cost of its runs (docs/SCALING.md).

Usage: project.py EPISODES_PER_CORE_SECOND DIR [DIR ...]

Each DIR is a results directory; every run record in it (ARM/run-NNN.json) gives the run's
cost in episodes: evolution, final evaluation, the merge's check and the champion rule. A
rank is one core computing one run at a time (--threads 1), as rank 0 hands runs out in the
runner's order (arm by arm, run by run) to the first rank free. Rank 0 only hands out and
writes, so R ranks have R - 1 workers.
"""
import glob
import heapq
import json
import os
import sys


def costs(directory):
    runs = []
    for path in sorted(glob.glob(os.path.join(directory, "*", "run-*.json"))):
        if path.endswith((".controller.json",)):
            continue
        r = json.load(open(path))
        check = (r.get("islands") or {}).get("check_episodes", 0)
        champion = (r.get("champion") or {}).get("episodes", 0)
        runs.append(r["episodes"] + r["final_episodes"] + check + champion)
    return runs


def makespan(runs, workers):
    free = [0.0] * workers
    heapq.heapify(free)
    end = 0.0
    for c in runs:
        start = heapq.heappop(free)
        heapq.heappush(free, start + c)
        end = max(end, start + c)
    return end


def main():
    rate = float(sys.argv[1])
    for directory in sys.argv[2:]:
        runs = costs(directory)
        total = sum(runs)
        print(f"## {directory}: {len(runs)} runs, {total:,} episodes, "
              f"{min(runs):,} to {max(runs):,} a run, mean {total / len(runs):,.0f}")
        print("| ranks | workers | wall time | efficiency | limit |")
        print("|---|---|---|---|---|")
        for ranks in [2, 16, 64, 256, 1024]:
            workers = ranks - 1
            span = makespan(runs, workers)
            eff = total / (workers * span)
            limit = "longest run" if span == max(runs) else "runs / workers"
            print(f"| {ranks} | {workers} | {span / rate:,.0f} s | {eff:.0%} | {limit} |")
        print()


if __name__ == "__main__":
    main()

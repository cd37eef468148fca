#!/usr/bin/env python3
"""One line per probe of results/probes: the overall mean, column A, column B, the ratio of
mean(B3, B5, B6) to mean(B0, B4, B8), and Sarle's bimodality coefficient per position, read
from each probe's report (table.md). Usage: calibration/probes/summary.py [RESULTS_DIR]"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results/probes")
print("| probe | overall | A, positions 0-8 | B, positions 0-8 | B hard / B easy | BC, positions 0-8 |")
print("|---|---|---|---|---|---|")
for table in sorted(root.glob("*/table.md")):
    text = table.read_text()
    head, spread = text.split("## Spread over runs", 1)
    a = [float(m) for m in re.findall(r"^\| \d \| (-?[\d.]+) \(", head, re.M)]
    overall = re.search(r"^\| overall \| ([\d.]+)", head, re.M).group(1)
    rows = re.findall(r"^\| \d \| ([\d.]+) \([\d.]+\) \| ([\d.–]+) \|", spread.split("\n## ")[0], re.M)
    b = [float(r[0]) for r in rows]
    bc = [r[1] for r in rows]
    ratio = (b[3] + b[5] + b[6]) / (b[0] + b[4] + b[8])
    print(f"| {table.parent.name} | {overall} | {', '.join(f'{v:.0f}' for v in a)} | "
          f"{', '.join(f'{v:.1f}' for v in b)} | {ratio:.2f} | {', '.join(bc)} |")

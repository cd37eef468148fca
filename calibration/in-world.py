#!/usr/bin/env python3
"""Writes an experiment file in another world: EXPERIMENT (a file of experiments/) with the
world of WORLD (a world file, such as a calibration's best-world.toml) as its [world] table.
Usage: calibration/in-world.py EXPERIMENT WORLD OUT"""
import sys

experiment, world, out = sys.argv[1:4]
text = open(experiment).read()
if "\n[world" in text:
    sys.exit(f"{experiment}: has a [world] table of its own")
lines = []
table = "[world]"
lines.append(table)
for line in open(world).read().splitlines():
    stripped = line.strip()
    if stripped.startswith("[") and stripped.endswith("]"):
        lines.append(f"[world.{stripped[1:-1]}]")
    elif stripped and not stripped.startswith("#"):
        lines.append(line)
# The world's tables go before the arms, where a file's top-level tables sit.
head, sep, arms = text.partition("\n[arms.")
with open(out, "w") as f:
    f.write(f"{head.rstrip()}\n\n# The world of {world}. [calibrated]\n" + "\n".join(lines) + "\n")
    f.write(sep + arms)

"""Evolve a controller with the paper's algorithm, then drive the robot with it through the
Gymnasium environment and plot its path and the box's.

    pip install ./python[examples]
    python python/examples/evolve_and_plot.py [OUT_DIR]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import islands

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")
out.mkdir(exist_ok=True)

# A short run of the paper's EA on all nine starting positions (the paper's: 4410 births).
report = islands.evolve(out / "best.json", population=30, births=600, seed=1, quiet=False)
print(f"evolved: overall fitness {report['overall']:.1f} after {report['births']} births")

controller = islands.Controller.load(out / "best.json")
env = islands.BoxPushingEnv(position=5)
observation, info = env.reset(seed=1)
controller.reset()
robot, box, total, done = [info["robot"]], [info["box"]], 0.0, False
while not done:
    action = np.array(controller.act(observation.tolist()))
    observation, reward, done, _, info = env.step(action)
    total += reward
    robot.append(info["robot"])
    box.append(info["box"])
print(f"position 5: return {total:.1f} (the trial's fitness {info['fitness']:.1f})")

robot, box = np.array(robot), np.array(box)
fig, ax = plt.subplots(figsize=(4, 8))
ax.plot(robot[:, 0], robot[:, 1], label="robot")
ax.plot(box[:, 0], box[:, 1], label="box")
ax.set_xlim(350, 650)
ax.invert_yaxis()  # the simulator's y runs downwards; the box is pushed up the corridor
ax.set_aspect("equal")
ax.set_xlabel("x (mm)")
ax.set_ylabel("y (mm)")
ax.legend()
fig.savefig(out / "trajectory.png", dpi=120, bbox_inches="tight")
print(f"wrote {out / 'trajectory.png'}")

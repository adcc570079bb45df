"""Two PUMA 560s carry one box as an augmented object (Theorem 2), from a scenario in Python.

A scenario is the same dataclass tree a YAML file gives; here the built-in `dual_puma_object` is
loaded, shortened, and changed in Python, then run: the simulated plant holds the box with one
weld per grasp, the servo computes F⊕ for the object, and the allocator splits it between the
arms at minimum effort, within the squeeze band.

    python examples/held_object.py
"""

import pathlib
import tempfile

import numpy as np

from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import KeyPose, load_scenario


def main(duration: float = 1.5) -> dict:
    scenario = load_scenario("dual_puma_object", [f"duration={duration:g}"])
    # One move of the box's centre: 10 cm up and a 0.2 rad roll in 1 s.
    scenario.trajectories[0].key_poses = [KeyPose(time=1.0, xyz=[0.75, 0.0, 0.70], rpy=[0.2, 0.0, 0.0])]
    with tempfile.TemporaryDirectory() as folder:
        result = run_scenario(scenario, pathlib.Path(folder) / "run")
        written = sorted(path.name for path in (pathlib.Path(folder) / "run").iterdir())
    metrics, log = result.metrics, result.log
    squeeze = log["internal_wrench"][:, 0]
    print(f"wrote {', '.join(written)}")
    print(f"box position error: max {1e3 * metrics['position_error_max']:.3f} mm")
    print(f"squeeze between the tools: {squeeze.min():.2f} to {squeeze.max():.2f} N (band 5 to 15 N)")
    print(f"largest |τ|/τ_limit: {metrics['torque_ratio_max']:.2f}")
    return {"metrics": metrics, "squeeze": (float(np.min(squeeze)), float(np.max(squeeze)))}


if __name__ == "__main__":
    main()

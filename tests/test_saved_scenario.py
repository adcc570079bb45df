"""The saved scenario.yaml is the run: loading it and running again gives the same log, bit for bit.

Every setting has one place: the dextrous section and the allocator run at the servo's rate, the
null-space damping of eq. (10) is the servo's alone, and the allocator's phase within the servo
period is the builder's, not a setting that the saved file could misstate.
"""

import numpy as np
import yaml

from opspace.diagrams import cli

# A held object with the allocator and the dextrous section, model errors drawn from a seed, and
# noisy sensors: every setting the builder derives something from.
OVERRIDES = [
    "duration=0.15",
    "controller_model.random_error=0.1",
    "controller_model.seed=3",
    "sensors.position_noise=1e-5",
    "sensors.velocity_noise=1e-4",
    "sensors.seed=5",
]


class _TagsIgnored(yaml.SafeLoader):
    """Reads Drake's tagged YAML (!Rpy, ...) as plain maps: only the keys are checked here."""


_TagsIgnored.add_multi_constructor("!", lambda loader, suffix, node: None)


def test_saved_scenario_reproduces_the_run_exactly(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    argv = ["run", "torso_bimanual_object", "--out", str(first), "--quiet"]
    for override in OVERRIDES:
        argv += ["--set", override]
    assert cli.main(argv) == 0
    saved = yaml.load((first / "scenario.yaml").read_text(), Loader=_TagsIgnored)
    # One place per setting: no rate of their own, no damping, no offset in the saved file.
    assert "rate" not in saved["dextrous"] and "damping" not in saved["dextrous"]
    assert "rate" not in saved["allocator"] and "offset" not in saved["allocator"]
    assert cli.main(["run", str(first / "scenario.yaml"), "--out", str(second), "--quiet"]) == 0
    assert (second / "scenario.yaml").read_text() == (first / "scenario.yaml").read_text()
    a, b = np.load(first / "log.npz"), np.load(second / "log.npz")
    assert sorted(a.files) == sorted(b.files)
    for key in a.files:
        # Bit for bit: the same systems at the same rates and phases, the same seeded draws.
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)

"""Contact lost under force control: the speed guard of the force-controlled directions.

`puma_surface_force`'s force loop (10 N along z, k_f = 14, k_vf = 80 1/s) when the surface is not
where it expects it. Without a guard the loop's force accelerates the tip until the loop's damping
balances it: measured with the guard off (`servo.force_speed_limit=inf`), with the table 5 cm
lower the tip hit at 0.16 m/s with an 82 N peak; with the table removed and 40 N asked for, it
was 32 cm below the plane after 0.9 s, at 0.48 m/s. With `servo.force_speed_limit` (0.1 m/s) the
tip follows the missing surface at no more than the limit.
"""

import numpy as np
import pytest

from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import load_scenario
from opspace.systems.estimator import DynamicParameterEstimator
from opspace.systems.servo import STATUS_CONTACT_LOST

SPEED_LIMIT = 0.1  # m/s, the default servo.force_speed_limit
# The guard's closed loop ẍ = k_vf (v_max − ẋ) is first order at k_vf = 80 1/s: the speed approaches
# the limit from below; 2 % covers the model's mismatch (Λ̂ held between estimator updates, the
# motion loop's residual coupling) at the logged 1 ms samples.
SPEED_TOLERANCE = 0.02 * SPEED_LIMIT
CONTACT_STIFFNESS = 1.0e5  # N/m, tip/table point contact (models/table/table.sdf)
TABLE_TOP = 0.40  # m, puma_surface_force's table top
TIP_RADIUS = 0.015  # m


def impact_bound(run, setpoint):
    """|F_d| + v_max √(k λ_z): the set-point plus the peak of an undamped contact spring k that
    stops the effective mass λ_z = Λ_zz (kg, the estimator's at the end of the run) arriving at
    v_max. The contact's Hunt-Crossley dissipation and the loop's damping only lower it."""
    plant = run.built.controller_plant
    estimator = DynamicParameterEstimator(
        plant=plant, frames=run.built.servo.operational_frames.configs, config=run.built.estimator.config
    )
    context = estimator.CreateDefaultContext()
    estimator.get_estimated_state_input_port().FixValue(
        context, np.concatenate([run.log["q"][-1], np.zeros(plant.num_velocities())])
    )
    estimator.ExecuteInitializationEvents(context)
    Lambda_zz = estimator.get_operational_model_output_port().Eval(context).Lambda[5, 5]
    return abs(setpoint) + SPEED_LIMIT * np.sqrt(CONTACT_STIFFNESS * Lambda_zz)


@pytest.fixture(scope="module")
def lower_table():
    return run_scenario(
        load_scenario(
            "puma_surface_force", ["duration=1.0", "directives[1].add_weld.X_PC.translation=[0.6,-0.15,0.35]"]
        )
    )


@pytest.mark.slow
def test_a_table_5_cm_lower_is_met_at_the_speed_limit_with_a_bounded_impact(lower_table):
    """Measured: 0.100 m/s, 36 N peak (bound ≈ 10 + 0.1 √(1e5 λ_z) ≈ 100 N); before: 0.16 m/s, 82 N."""
    metrics, log = lower_table.metrics, lower_table.log
    assert metrics["force_direction_speed_max"] <= SPEED_LIMIT + SPEED_TOLERANCE
    assert metrics["force_measured_max"] <= impact_bound(lower_table, 10.0)
    assert metrics["contact_lost_fraction"] > 0  # while falling the 5 cm
    # Contact was made: the tip rests on the lower table at 10 N by the end (within 5 %).
    np.testing.assert_allclose(log["force_measured"][-1, 5], -10.0, rtol=0.05)


@pytest.mark.slow
def test_with_the_table_removed_the_tip_descends_at_the_speed_limit():
    """40 N asked for, no surface: after 0.9 s the tip is at most v_max (t − t_0) below its start,
    the guard acting (status bit 3, contact lost) on every sample once the set-point exceeds what
    v_max allows. Measured: 8.6 cm below after 0.9 s, 0.100 m/s."""
    run = run_scenario(
        load_scenario(
            "puma_surface_force",
            ["duration=0.9", "directives=[]", "forces[0].setpoints[1].wrench=[0,0,0,0,0,-40.0]"],
        )
    )
    log, metrics = run.log, run.metrics
    assert metrics["force_direction_speed_max"] <= SPEED_LIMIT + SPEED_TOLERANCE
    drop = log["p_measured"][0, 2] - log["p_measured"][-1, 2]
    assert drop <= (SPEED_LIMIT + SPEED_TOLERANCE) * log["time"][-1]
    assert drop > 0.5 * SPEED_LIMIT * log["time"][-1]  # it does follow the set-point down
    late = log["time"] > 0.2
    assert np.all((log["status"][late] & STATUS_CONTACT_LOST) > 0)


@pytest.mark.slow
def test_puma_surface_drop_follows_the_drop_at_the_speed_limit_and_holds_the_force_on_the_lower_table():
    """The built-in scenario: the tip slides over the edge of its table onto one 5 cm lower. It
    descends at no more than v_max (measured 0.100 m/s), reports contact lost meanwhile, lands with
    an impact within the spring bound (measured 41 N), and holds 10 N ± 5 % on the lower table."""
    scenario = load_scenario("puma_surface_drop")
    run = run_scenario(scenario)
    log, metrics = run.log, run.metrics
    assert metrics["force_direction_speed_max"] <= SPEED_LIMIT + SPEED_TOLERANCE
    assert metrics["force_measured_max"] <= impact_bound(run, 10.0)
    lost = (log["status"] & STATUS_CONTACT_LOST) > 0
    assert lost.any() and not lost[log["time"] > 3.0].any()
    z = log["p_measured"][:, 2]
    np.testing.assert_allclose(z[-1], TABLE_TOP - 0.05 + TIP_RADIUS, atol=1e-3)  # on the lower top
    late = log["time"] > 3.0
    np.testing.assert_allclose(log["force_measured"][late, 5], -10.0, rtol=0.05)

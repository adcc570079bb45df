"""Where the singularity bound acts, and what it does to Λ, over uniformly random configurations.

The estimator bounds the effective mass of the scaled operational space (rotational rows of J
times the arm's characteristic length L, `systems/operational_space.py`) by M_max, by default the
arm's moving mass over δ² (δ = 0.02). This study draws configurations uniformly within the joint
limits of an arm, evaluates the estimator's model at each (the estimator's own initialization
event, so exactly what a run would hold), and compares it with the exact, unbounded model:

    Λ_exact = D (D J A⁻¹ Jᵀ D)⁻¹ D,   p_exact = (A⁻¹ Jᵀ Λ_exact)ᵀ g,

with the same D. It also counts where the previous bound (every eigenvalue of the unscaled, mixed
kg / kg·m² Λ below 500) would have acted, for comparison. Relative changes are measured in the
scaled, single-unit norm: ‖D⁻¹ (Λ − Λ_exact) D⁻¹‖₂ / ‖D⁻¹ Λ_exact D⁻¹‖₂ (kg / kg) and
‖p − p_exact‖ / ‖p_exact‖ with p scaled the same way (D⁻¹ p in N).
"""

from __future__ import annotations

import pathlib

import numpy as np

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.estimator import DynamicParameterEstimator, DynamicParameterEstimatorConfig
from opspace.systems.operational_frames import OperationalFrameConfig

REPOSITORY = pathlib.Path(__file__).resolve().parents[1]
UR5_PACKAGE = REPOSITORY / "tests" / "data" / "third_party" / "ur_description"

# Arms of the study: (robot, operational frame). The UR5 is the vendor's file, when present.
SINGULARITY_STUDY_ARMS = {
    "PUMA 560": (
        RobotConfig(file="package://opspace_models/puma560/puma560.urdf"),
        OperationalFrameConfig(frame="tool_tip"),
    ),
    "UR5 (vendor)": (
        RobotConfig(
            file=str(UR5_PACKAGE / "urdf" / "ur5_robot.urdf"), package_paths={"ur_description": str(UR5_PACKAGE)}
        ),
        OperationalFrameConfig(frame="ee_link", offset=[0.0, 0.0, 0.05]),
    ),
    "iiwa 14 (n = 7)": (
        RobotConfig(file="package://opspace_models/iiwa14/iiwa14.urdf"),
        OperationalFrameConfig(frame="iiwa_link_7", offset=[0.0, 0.0, 0.1]),
    ),
}
LEGACY_MAX_EFFECTIVE_INERTIA = 500.0  # kg or kg·m², the previous bound on the unscaled Λ


def available_arms() -> dict:
    """The study's arms whose model files are on disk (the UR5 lives in the test data)."""
    arms = {}
    for name, (robot, frame) in SINGULARITY_STUDY_ARMS.items():
        if robot.file.startswith("package://") or pathlib.Path(robot.file).is_file():
            arms[name] = (robot, frame)
    return arms


def estimator_model(estimator: DynamicParameterEstimator, context, x: np.ndarray):
    """The model the estimator holds after an update at state x (its initialization event)."""
    estimator.get_estimated_state_input_port().FixValue(context, x)
    estimator.ExecuteInitializationEvents(context)
    return estimator.get_operational_model_output_port().Eval(context)


def singularity_study(
    *,
    robot: RobotConfig,
    frame: OperationalFrameConfig,
    samples: int,
    seed: int,
    config: DynamicParameterEstimatorConfig | None = None,
) -> dict:
    """The bound over `samples` configurations uniform within the joint limits.

    Returns:
        `bounded` (per sample: the estimator's bound acted), `legacy_bounded` (the previous bound
        would have), `largest_effective_mass` (kg, exact, scaled), `Lambda_change`, `p_change`
        (relative, NaN where the bound did not act), and `fraction`, `legacy_fraction`,
        `max_effective_inertia` (M_max, kg), `characteristic_length` (L, m), `samples`, `seed`.
    """
    plant = make_controller_plant(robot)
    estimator = DynamicParameterEstimator(
        plant=plant, frames=[frame], config=config or DynamicParameterEstimatorConfig()
    )
    context = estimator.CreateDefaultContext()
    D = np.where(estimator.operational_frames.rotational_rows(), estimator.characteristic_length, 1.0)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    lower, upper = np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi)
    rng = np.random.default_rng(seed)
    bounded, legacy, largest, Lambda_change, p_change = [], [], [], [], []
    velocities = np.zeros(plant.num_velocities())
    for _ in range(samples):
        q = rng.uniform(lower, upper)
        model = estimator_model(estimator, context, np.concatenate([q, velocities]))
        Lambda_inverse = model.J @ model.A_inv @ model.J.T
        scaled_inverse = D[:, None] * Lambda_inverse * D[None, :]
        sigma = np.linalg.eigvalsh(0.5 * (scaled_inverse + scaled_inverse.T))
        largest.append(1.0 / sigma[0])
        sigma_unscaled = np.linalg.eigvalsh(0.5 * (Lambda_inverse + Lambda_inverse.T))
        legacy.append(sigma_unscaled[0] < 1.0 / LEGACY_MAX_EFFECTIVE_INERTIA)
        bounded.append(model.bounded)
        if model.bounded:
            Lambda_scaled_exact = np.linalg.inv(scaled_inverse)
            Lambda_scaled = model.Lambda / D[:, None] / D[None, :]
            Lambda_change.append(
                np.linalg.norm(Lambda_scaled - Lambda_scaled_exact, 2) / np.linalg.norm(Lambda_scaled_exact, 2)
            )
            Lambda_exact = D[:, None] * Lambda_scaled_exact * D[None, :]
            p_exact = (model.A_inv @ model.J.T @ Lambda_exact).T @ model.g
            p_change.append(np.linalg.norm((model.p - p_exact) / D) / max(np.linalg.norm(p_exact / D), 1e-300))
        else:
            Lambda_change.append(np.nan)
            p_change.append(np.nan)
    bounded = np.array(bounded)
    legacy = np.array(legacy)
    return {
        "bounded": bounded,
        "legacy_bounded": legacy,
        "largest_effective_mass": np.array(largest),
        "Lambda_change": np.array(Lambda_change),
        "p_change": np.array(p_change),
        "fraction": float(bounded.mean()),
        "legacy_fraction": float(legacy.mean()),
        "max_effective_inertia": estimator.max_effective_inertia,
        "characteristic_length": estimator.characteristic_length,
        "samples": samples,
        "seed": seed,
    }


SINGULARITY_TABLE_COLUMNS = [
    "arm",
    "L (m)",
    "M_max (kg)",
    "bound acts",
    "old bound",
    "eff. mass (kg)",
    "ΔΛ med / max",
    "Δp med / max",
]
SINGULARITY_TABLE_WIDTHS = [1.5, 0.6, 0.9, 1.1, 1.0, 1.2, 1.1, 1.1]


def _spread(values: np.ndarray, mask: np.ndarray) -> str:
    values = values[mask]
    return f"{np.median(values):.0%} / {values.max():.0%}" if len(values) else "—"


def singularity_table_rows(studies: dict[str, dict]) -> list[list[str]]:
    """One row per arm for the report's table."""
    rows = []
    for name, study in studies.items():
        acted = np.asarray(study["bounded"], dtype=bool)
        largest = study["largest_effective_mass"][acted]
        rows.append(
            [
                name,
                f"{float(study['characteristic_length']):.3g}",
                f"{float(study['max_effective_inertia']):.3g}",
                f"{float(study['fraction']):.1%} of {int(study['samples'])}",
                f"{float(study['legacy_fraction']):.1%}",
                f"{np.median(largest):.3g}" if len(largest) else "—",
                _spread(study["Lambda_change"], acted),
                _spread(study["p_change"], acted),
            ]
        )
    return rows


def save_studies(studies: dict[str, dict], folder: pathlib.Path) -> None:
    """Each arm's arrays as singularity_<k>.npz (with its name), for the report to read back."""
    folder.mkdir(parents=True, exist_ok=True)
    for k, (name, study) in enumerate(studies.items()):
        np.savez_compressed(folder / f"singularity_{k}.npz", name=np.array(name), **study)


def load_studies(folder: pathlib.Path) -> dict[str, dict]:
    studies = {}
    for path in sorted(folder.glob("singularity_*.npz")):
        with np.load(path) as data:
            studies[str(data["name"])] = {key: data[key] for key in data.files if key != "name"}
    return studies


CONTACT_LOSS_COLUMNS = ["run", "max speed (m/s)", "max force (N)", "contact lost", "speed limit (m/s)"]
CONTACT_LOSS_WIDTHS = [2.2, 1.0, 1.0, 1.0, 1.0]


def contact_loss_rows(runs: list[tuple[str, dict, float]]) -> list[list[str]]:
    """(label, metrics, force_speed_limit) per run -> rows of the contact-loss table."""
    return [
        [
            label,
            f"{metrics['force_direction_speed_max']:.3f}",
            f"{metrics['force_measured_max']:.1f}",
            f"{metrics['contact_lost_fraction']:.1%}",
            f"{limit:g}",
        ]
        for label, metrics, limit in runs
    ]

"""The report's "Robustness" section: what an imperfect model, an unknown payload and noisy sensors
cost, measured with the product's own scenario keys (`controller_model`, `sensors`,
`servo.tasks[*].ki`).

Every number comes from an ordinary run whose scenario.yaml, log.npz and metrics.json land in
`<report>/robustness/...`, so each can be rerun by hand with `opspace run <folder>/scenario.yaml`.

- Model error: `controller_model.random_error=0.2` with seeds 1..N (each link's mass and inertia
  drawn in ±20 %), on the single arm (puma_free_motion) and on a held object (dual_puma_object),
  over the first `DRAW_DURATION` seconds of each scenario.
- Payload: an unknown solid sphere at the PUMA's tool tip (`controller_model.unknown_payloads`),
  with the scenario's gains, with stiffer gains, and with those gains plus integral action.
- Noise: `sensors.*` on puma_surface_force, logged at every servo tick so that the tick-to-tick
  torque change is measured.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import numpy as np
from matplotlib.figure import Figure

from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_SIZE,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_table,
    add_text_block,
    new_page,
    wrap,
)

DRAWS = 20
DRAW_ERROR = 0.2
DRAW_DURATION = 3.0
DRAW_SCENARIOS = ("puma_free_motion", "dual_puma_object")

PAYLOAD_SCENARIO = "puma_free_motion"
PAYLOAD_FRAME = ("puma", "tool_tip")
PAYLOAD_MASSES = (0.0, 1.0, 3.0, 5.0)
# A triple pole at −20 rad/s: (s + 20)³ = s³ + 60 s² + 1200 s + 8000 (k_v, k_p, k_i).
PID_GAINS = {"kp": 1200.0, "kv": 60.0, "ki": 8000.0}
INTEGRAL_LIMIT = 50.0
AT_REST_WINDOW = 0.2

NOISE_SCENARIO = "puma_surface_force"
NOISE_CASES = (
    ("no noise", []),
    ("σq = 1e-4 rad", ["sensors.position_noise=1e-4"]),
    ("σv = 1e-2 rad/s", ["sensors.velocity_noise=1e-2"]),
    ("σq, σv together", ["sensors.position_noise=1e-4", "sensors.velocity_noise=1e-2"]),
    ("17-bit encoders", [f"sensors.encoder_resolution={2 * np.pi / 2**17:.6g}"]),
    ("wrist σ = 0.05 N·m, 0.5 N", ["sensors.wrench_noise=[0.05, 0.5]"]),
)


@dataclasses.dataclass
class PayloadRow:
    mass: float
    configuration: str
    rms: float
    peak: float
    at_rest: float


def position_error(log: dict) -> np.ndarray:
    """‖p_d − p‖ of the first operational frame at every sample, m."""
    return np.linalg.norm(log["p_desired"][:, :3] - log["p_measured"][:, :3], axis=1)


def at_rest_error(log: dict, window: float = AT_REST_WINDOW) -> float:
    """The largest position error over the last `window` seconds (after the last move), m."""
    time = log["time"]
    return float(position_error(log)[time >= time[-1] - window].max())


def torque_rate_rms(log: dict) -> float:
    """rms over samples and joints of the change of the commanded torque between samples, N·m."""
    return float(np.sqrt(np.mean(np.diff(log["tau"], axis=0) ** 2)))


def draw_requests(context, name: str) -> list[tuple[str, list[str], str, str]]:
    """(scenario, overrides, subdir, label) of the scenario's first DRAW_DURATION seconds (unless
    the report sets the duration), exact and with each of the seeded draws."""
    base = [] if any(o.startswith("duration=") for o in context.overrides) else [f"duration={DRAW_DURATION:g}"]
    requests = [(name, base, f"robustness/{name}_exact", f"{name} exact model")]
    for seed in range(1, context.robustness_draws + 1):
        overrides = [*base, f"controller_model.random_error={DRAW_ERROR:g}", f"controller_model.seed={seed}"]
        requests.append((name, overrides, f"robustness/{name}_draw_{seed:02d}", f"{name} draw {seed}"))
    return requests


def draw_runs(context, name: str):
    nominal, *draws = [
        context.run(scenario, overrides, subdir=subdir, label=label)
        for scenario, overrides, subdir, label in draw_requests(context, name)
    ]
    return nominal, draws


def payload_requests(context) -> list[tuple[float, str, tuple[str, list[str], str, str]]]:
    """(mass, configuration, (scenario, overrides, subdir, label)) of every payload run."""
    requests = []
    robot, frame = PAYLOAD_FRAME
    pid = [f"servo.tasks[0].kp=[{PID_GAINS['kp']:g}]", f"servo.tasks[0].kv=[{PID_GAINS['kv']:g}]"]
    integral = [f"servo.tasks[0].ki=[{PID_GAINS['ki']:g}]", f"servo.tasks[0].integral_limit=[{INTEGRAL_LIMIT:g}]"]
    configurations = (
        ("scenario gains", []),
        ("stiffer gains", pid),
        ("stiffer gains + integral", pid + integral),
    )
    for mass in PAYLOAD_MASSES:
        payload = (
            [f"controller_model.unknown_payloads=[{{robot: {robot}, frame: {frame}, mass: {mass:g}}}]"] if mass else []
        )
        for label, overrides in configurations:
            if mass in (1.0, 3.0) and label == "stiffer gains":
                continue  # the 5 kg row shows what the stiffer gains alone do
            slug = label.replace(" + ", "_").replace(" ", "_")
            run = (
                PAYLOAD_SCENARIO,
                payload + overrides,
                f"robustness/payload_{mass:g}kg_{slug}",
                f"{mass:g} kg, {label}",
            )
            requests.append((mass, label, run))
    return requests


def payload_rows(context) -> list[PayloadRow]:
    rows = []
    for mass, label, (scenario, overrides, subdir, run_label) in payload_requests(context):
        run = context.run(scenario, overrides, subdir=subdir, label=run_label)
        error = position_error(run.log)
        rows.append(
            PayloadRow(
                mass=mass,
                configuration=label,
                rms=float(np.sqrt(np.mean(error**2))),
                peak=float(error.max()),
                at_rest=at_rest_error(run.log),
            )
        )
    return rows


def noise_requests(context) -> list[tuple[str, list[str], str, str]]:
    return [
        (NOISE_SCENARIO, ["logging.period=0.001", "sensors.seed=1", *overrides], f"robustness/noise_{k}", label)
        for k, (label, overrides) in enumerate(NOISE_CASES)
    ]


def noise_runs(context):
    return [
        (label, context.run(scenario, overrides, subdir=subdir, label=label))
        for scenario, overrides, subdir, label in noise_requests(context)
    ]


def planned_runs(context) -> list[tuple[str, list[str], str]]:
    """(scenario, overrides, subdir) of every run robustness_pages asks `context.run` for."""
    requests = []
    if any(name in context.scenario_names for name in DRAW_SCENARIOS):
        for name in DRAW_SCENARIOS:
            if name in context.scenario_names:
                requests += draw_requests(context, name)
    if PAYLOAD_SCENARIO in context.scenario_names:
        requests += [run for _, _, run in payload_requests(context)]
    if NOISE_SCENARIO in context.scenario_names:
        requests += noise_requests(context)
    return [(scenario, overrides, subdir) for scenario, overrides, subdir, _ in requests]


def _mm(value: float) -> str:
    return f"{1e3 * value:.3g} mm"


def _newtons(value) -> str:
    """A force metric; '—' where the run has none (metrics.json's null: no holding phase)."""
    return "—" if value is None or not np.isfinite(value) else f"{value:.3g} N"


def model_error_page(context, number: int) -> Figure:
    names = [name for name in DRAW_SCENARIOS if name in context.scenario_names]
    studies = {name: draw_runs(context, name) for name in names}
    duration = min(nominal.scenario.duration for nominal, _ in studies.values())
    figure = new_page(
        f"{number}  Robustness: the controller's model ±{100 * DRAW_ERROR:g} %",
        subtitle=f"{context.robustness_draws} seeded draws of every link's mass and inertia, "
        f"first {duration:g} s of each scenario",
    )
    intro = wrap(
        "The simulated robots are always the model files as written; the controller's own model of them "
        f"(`controller_model.random_error={DRAW_ERROR:g}`, "
        f"`controller_model.seed=1..{context.robustness_draws}`) has each link's mass "
        f"and rotational inertia scaled by independent draws, uniform in ±{100 * DRAW_ERROR:g} %. The exact model's "
        "error is the first row of each table. Outputs: "
        f"{context.out_dir / 'robustness'}/<scenario>_draw_<seed>/."
    )
    top = add_text_block(figure, intro)
    width = (MARGIN_RIGHT - MARGIN_LEFT - 0.04) / max(len(names), 1)
    for i, name in enumerate(names):
        nominal, draws = studies[name]
        rms = np.array([run.metrics["position_error_rms"] for run in draws])
        peak = np.array([run.metrics["position_error_max"] for run in draws])
        left = MARGIN_LEFT + i * (width + 0.04)
        rows = [
            ["exact model", _mm(nominal.metrics["position_error_rms"]), _mm(nominal.metrics["position_error_max"])],
            ["draws: min", _mm(rms.min()), _mm(peak.min())],
            ["draws: median", _mm(np.median(rms)), _mm(np.median(peak))],
            ["draws: max", _mm(rms.max()), _mm(peak.max())],
        ]
        add_table(
            figure,
            [name, "position error rms", "position error max"],
            rows,
            rect=(left, top - 0.24, width, 0.22),
            fontsize=BODY_SIZE,
        )
        axes = figure.add_axes((left + 0.05, BODY_BOTTOM + 0.05, width - 0.06, top - 0.36 - BODY_BOTTOM))
        axes.hist(1e3 * rms, bins=10, color="C0", alpha=0.8, label=f"{len(draws)} draws")
        axes.axvline(1e3 * nominal.metrics["position_error_rms"], color="k", linestyle="--", label="exact model")
        axes.set_xlabel("position error rms, mm")
        axes.set_ylabel("draws")
        axes.set_title(name, fontsize=BODY_SIZE)
        axes.legend(fontsize=SMALL_SIZE)
        axes.grid(True, alpha=0.3)
    return figure


def payload_page(context, number: int) -> Figure:
    figure = new_page(
        f"{number}  Robustness: a payload the controller does not know",
        subtitle=f"{PAYLOAD_SCENARIO}, a solid sphere at the tool tip (controller_model.unknown_payloads)",
    )
    intro = wrap(
        "The simulated PUMA carries a payload its controller's model leaves out. Three controllers: the scenario's "
        "gains (k_p = 400, k_v = 40); stiffer gains, "
        f"k_p = {PID_GAINS['kp']:g}, k_v = {PID_GAINS['kv']:g} (ω_n = 35 rad/s, ζ = 0.87); "
        "and the same with integral action in the motion "
        f"directions, k_i = {PID_GAINS['ki']:g} (servo.tasks[0].ki), a triple pole at −20 rad/s, its acceleration "
        f"kept within ±{INTEGRAL_LIMIT:g} m/s² and frozen while torques saturate (anti-windup). 'At rest': the largest "
        f"error over the last {AT_REST_WINDOW:g} s, after the last move. Outputs: "
        f"{context.out_dir / 'robustness'}/payload_<mass>_<controller>/."
    )
    top = add_text_block(figure, intro)
    rows = [
        [f"{row.mass:g} kg", row.configuration, _mm(row.rms), _mm(row.peak), _mm(row.at_rest)]
        for row in payload_rows(context)
    ]
    height = 0.042 * (len(rows) + 1)
    add_table(
        figure,
        ["payload", "controller", "position error rms", "position error max", "at rest"],
        rows,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[0.8, 2.0, 1.3, 1.3, 1.0],
        fontsize=BODY_SIZE,
    )
    return figure


def noise_page(context, number: int) -> Figure:
    figure = new_page(
        f"{number}  Robustness: sensor noise and quantisation",
        subtitle=f"{NOISE_SCENARIO}, seeded noise on what the controller measures (sensors.*); logs at every tick",
    )
    intro = wrap(
        "The controller measures q, v (and the wrist wrench) through seeded Gaussian noise, drawn per servo tick, and "
        "optionally an encoder's quantisation of q; the logs keep the true state. Torque rate: rms over ticks and "
        "joints of the commanded torque's tick-to-tick change. Force error: the normal force's rms error during the "
        "holding phase, as metrics.json gives it. Outputs: "
        f"{context.out_dir / 'robustness'}/noise_<k>/."
    )
    top = add_text_block(figure, intro)
    rows = []
    for label, run in noise_runs(context):
        rows.append(
            [
                label,
                f"{torque_rate_rms(run.log):.3g} N·m",
                _mm(run.metrics["position_error_rms"]),
                _newtons(run.metrics.get("force_error_rms")),
            ]
        )
    height = 0.045 * (len(rows) + 1)
    add_table(
        figure,
        ["measurement", "torque rate rms", "position error rms", "force error rms"],
        rows,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[2.0, 1.2, 1.2, 1.2],
        fontsize=BODY_SIZE,
    )
    return figure


CONTACT_LOSS_SCENARIO = "puma_surface_drop"


def contact_loss_page(context, number: int) -> Figure:
    """The force loop when the surface is not where it expects it: the same runs as the
    singularity section's contact-loss table (shared through the report's run cache)."""
    from opspace.reports.report import contact_loss_runs
    from opspace.reports.singularity_study import CONTACT_LOSS_COLUMNS, CONTACT_LOSS_WIDTHS, contact_loss_rows

    figure = new_page(
        f"{number}  Robustness: contact lost under force control",
        subtitle="puma_surface_force with its surface moved or removed, and puma_surface_drop",
    )
    intro = wrap(
        "A surface that is not where the force loop expects it: the table 5 cm lower, removed (with a 40 N "
        "set-point), or dropping away under the sliding tip (puma_surface_drop). Where contact is lost the "
        "force-controlled translation is velocity controlled at servo.force_speed_limit (status bit 3), so the tip "
        "follows the missing surface at no more than that speed and meets it with a bounded impact. 'no guard': "
        "the limit set to infinity."
    )
    top = add_text_block(figure, intro)
    table = contact_loss_rows(contact_loss_runs(context))
    height = 0.045 * (len(table) + 1)
    add_table(
        figure,
        CONTACT_LOSS_COLUMNS,
        table,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=CONTACT_LOSS_WIDTHS,
        fontsize=BODY_SIZE,
    )
    return figure


def robustness_pages(context, number: int) -> Iterable[Figure]:
    if any(name in context.scenario_names for name in DRAW_SCENARIOS):
        yield model_error_page(context, number)
    if PAYLOAD_SCENARIO in context.scenario_names:
        yield payload_page(context, number)
    if NOISE_SCENARIO in context.scenario_names:
        yield noise_page(context, number)
    if CONTACT_LOSS_SCENARIO in context.scenario_names:
        yield contact_loss_page(context, number)


def applies(context) -> bool:
    return any(
        name in context.scenario_names
        for name in (*DRAW_SCENARIOS, PAYLOAD_SCENARIO, NOISE_SCENARIO, CONTACT_LOSS_SCENARIO)
    )

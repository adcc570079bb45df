"""C source of the compiled per-tick kernels, generated from a plant's closed forms.

`kernel_source(dynamics)` emits one C translation unit for a `SymbolicDynamics`
(`systems.symbolic_kinematics.derive_dynamics`), with:

* `opspace_servo_terms(x, out)`: for every operational frame R_WO (9, row-major), p_WO (3),
  J_WO (6×nv, row-major, rows [ω; v] in world), J̇v (6); then b(q, v) (nv). Straight-line code,
  one `const double` per node of the cleaned graph (each shared subexpression once).
* `opspace_estimator_terms(x, out)`: A (nv×nv, row-major), g = −τ_g (nv), then each frame's J_WO.
* `opspace_estimator_model(x, ε, D, out)`: the estimator's whole model from those terms, as
  `systems.operational_space.operational_space_model` computes it (A⁻¹ through Cholesky, Λ by the
  bounded inverse of J A⁻¹ Jᵀ through a cyclic Jacobi eigen-decomposition, J̄, N_T, p, N_T g, N_T A).
* `opspace_servo_tick(...)`: the servo law of `OperationalSpaceServo.CalcControl` (non-augmented
  mode) on those terms: the motion and force loops, integral action with its anti-windup, the
  force-direction speed guard, torque saturation and the non-finite checks: it reads the state,
  the desired motion and wrenches and the estimator's model, and writes Γ, F, the null-space force,
  ∫e and the status, holding the last values (not writing them) when anything is non-finite.
* `opspace_augmented_tick(...)`: the same for an augmented object (`_augmented_control`, eq. 14):
  each effector's own dynamics a_i, F⊕ = Σ a_i + F_L with the load's Newton–Euler wrench F_L
  (`operational_space.load_wrench`), Γ = Jᵀ a + J_1ᵀ F_L + N_T (g + b − k_vn A v).

Gains and limits come in parameter blocks (`parameter_layout`, `augmented_parameter_layout`), so
one compiled model serves any servo configuration; the C code addresses their entries (and the
model's, `model_layout`) by generated `#define` offsets.

Sizes (nq, nv, m, frames and their rows) are compile-time constants of the model, which is why the
compiled object is cached by the model's fingerprint (`systems/compiled_kernel.py`).
"""

from __future__ import annotations

import numpy as np

from opspace.systems.expression_graph import ADD, CONST, COS, DIV, FUNC, MUL, NEG, SIN, VAR

# C names of the graph's opaque functions (expression_graph._FUNCTIONS codes).
_C_FUNCTIONS = {
    1: "sqrt",
    2: "fabs",
    3: "exp",
    4: "log",
    5: "tan",
    6: "asin",
    7: "acos",
    8: "atan",
    9: "atan2",
    10: "sinh",
    11: "cosh",
    12: "tanh",
    13: "fmin",
    14: "fmax",
    15: "ceil",
    16: "floor",
    17: "pow",
}

# Bump when the generated code's meaning changes (part of the cache key with the sources' hash).
CODE_VERSION = 4


def _literal(value: float) -> str:
    text = repr(float(value))  # shortest round-trip form: the C compiler reads the same double
    if "e" not in text and "." not in text:
        text += ".0"
    return f"({text})" if value < 0 else text


def _reachable(graph, roots) -> list[int]:
    seen = set()
    stack = [int(r) for r in roots]
    while stack:
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        stack.extend(graph.children(n))
    return sorted(seen)


def _atom(graph, node: int) -> str:
    key = graph.key(node)
    if key[0] == CONST:
        return _literal(key[1])
    if key[0] == VAR:
        return f"x[{key[1]}]"
    return f"t{node}"


def _render(graph, node: int) -> str:
    key = graph.key(node)
    code = key[0]
    if code == ADD:
        parts = [_literal(key[1])] if key[1] != 0.0 else []
        for coefficient, term in key[2]:
            atom = _atom(graph, term)
            if coefficient == 1.0:
                parts.append(atom)
            elif coefficient == -1.0:
                parts.append(f"-{atom}")
            else:
                parts.append(f"{_literal(coefficient)}*{atom}")
        return " + ".join(parts)
    if code == NEG:
        return f"-{_atom(graph, key[1])}"
    if code == MUL:
        numerator, denominator = [], []
        for base, exponent in key[1]:
            (numerator if exponent > 0 else denominator).extend([_atom(graph, base)] * abs(exponent))
        text = "*".join(numerator) if numerator else "1.0"
        if denominator:
            text = f"({text})/({'*'.join(denominator)})"
        return text
    if code == DIV:
        return f"{_atom(graph, key[1])}/{_atom(graph, key[2])}"
    if code == SIN:
        return f"sin({_atom(graph, key[1])})"
    if code == COS:
        return f"cos({_atom(graph, key[1])})"
    if code == FUNC:
        return f"{_C_FUNCTIONS[key[1]]}({', '.join(_atom(graph, a) for a in key[2])})"
    return _atom(graph, node)


def c_function(graph, name: str, outputs: list[np.ndarray]) -> str:
    """`void name(const double* x, double* out)`: the node arrays, flattened in order, into out."""
    roots = np.concatenate([np.asarray(a, dtype=np.int64).ravel() for a in outputs]) if outputs else []
    lines = [f"void {name}(const double* restrict x, double* restrict out) {{"]
    for node in _reachable(graph, roots):
        if graph.key(node)[0] in (CONST, VAR):
            continue
        lines.append(f"  const double t{node} = {_render(graph, node)};")
    for i, node in enumerate(roots):
        lines.append(f"  out[{i}] = {_atom(graph, int(node))};")
    lines.append("}")
    return "\n".join(lines)


def servo_terms_size(model) -> int:
    nv = model.num_velocities
    return len(model.frames) * (9 + 3 + 6 * nv + 6) + nv


def estimator_terms_size(model) -> int:
    nv = model.num_velocities
    return nv * nv + nv + len(model.frames) * 6 * nv


# Parameter block of opspace_servo_tick (doubles), in this order; sizes for m directions, n velocities.
# The C code addresses each entry by a generated `#define SP_<name>` offset.
def parameter_layout(m: int, n: int) -> list[tuple[str, int]]:
    return [
        ("Kp", m * m),
        ("Kv", m * m),
        ("Omega", m * m),
        ("Omega_Kp", m * m),
        ("Omega_Kv", m * m),
        ("damping", m * m),
        ("Omega_bar_gain", m * m),
        ("Omega_bar_Kf", m * m),
        ("Omega_Ki", m * m),
        ("Omega_Ki_pinv", m * m),
        ("integral_limit", m),
        ("guard_axes", m * m),  # up to m unit vectors (rows), the first guard_count used
        ("guard_acceleration", m),
        ("torque_lower", n),
        ("torque_upper", n),
        ("torque_middle", n),
        ("torque_half_range", n),
        ("null_space_damping", 1),
        ("has_force", 1),
        ("saturate", 1),
        ("integral_on", 1),
        ("rate", 1),
        ("guard_count", 1),
    ]


# Parameter block of opspace_augmented_tick (doubles): m the object's directions (each frame's),
# n velocities. Addressed by `#define AP_<name>` offsets.
def augmented_parameter_layout(m: int, n: int) -> list[tuple[str, int]]:
    return [
        ("Kp", m * m),
        ("Kv", m * m),
        ("Omega_Ki", m * m),
        ("Omega_Ki_pinv", m * m),
        ("integral_limit", m),
        ("torque_lower", n),
        ("torque_upper", n),
        ("torque_middle", n),
        ("torque_half_range", n),
        ("null_space_damping", 1),
        ("saturate", 1),
        ("integral_on", 1),
        ("rate", 1),
        ("has_load", 1),
        ("load_inertia", 36),  # M_O, 6×6 row-major, about O in the object's frame O
        ("gravity", 3),
    ]


def model_layout(m: int, n: int) -> list[tuple[str, int]]:
    """The estimator's model as the tick reads it (doubles), in this order (`#define MD_<name>`)."""
    return [
        ("Lambda", m * m),
        ("Jbar", n * m),
        ("p", m),
        ("N_T_g", n),
        ("N_T_A", n * n),
        ("N_T", n * n),
        ("J", m * n),
        ("A_inv", n * n),
        ("has_null_space", 1),
        ("bounded", 1),
    ]


def _offsets(prefix: str, layout) -> list[str]:
    lines, offset = [], 0
    for name, size in layout:
        lines.append(f"#define {prefix}_{name} {offset}")
        offset += size
    lines.append(f"#define {prefix}_SIZE {offset}")
    return lines


_TICK = r"""
/* log(R_WD R_WEᵀ) as a rotation vector: systems.operational_space.rotation_error, line by line. */
static void rotation_error(const double* R_WD, const double* R_WE, double* e) {
  double r[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r[3 * i + j] = R_WD[3 * i] * R_WE[3 * j] + R_WD[3 * i + 1] * R_WE[3 * j + 1] + R_WD[3 * i + 2] * R_WE[3 * j + 2];
  const double sx = r[7] - r[5], sy = r[2] - r[6], sz = r[3] - r[1];
  const double two_sin = sqrt(sx * sx + sy * sy + sz * sz);
  double cos_angle = 0.5 * (r[0] + r[4] + r[8] - 1.0);
  cos_angle = cos_angle < -1.0 ? -1.0 : (cos_angle > 1.0 ? 1.0 : cos_angle);
  const double angle = atan2(0.5 * two_sin, cos_angle);
  if (angle < 1e-9) { e[0] = 0.5 * sx; e[1] = 0.5 * sy; e[2] = 0.5 * sz; return; }
  if (OPSPACE_PI - angle > 1e-6) {
    const double scale = angle / two_sin;
    e[0] = sx * scale; e[1] = sy * scale; e[2] = sz * scale; return;
  }
  double B[9];
  for (int i = 0; i < 9; ++i) B[i] = 0.5 * (r[i] + (i % 4 == 0 ? 1.0 : 0.0));
  int column = 0;
  if (B[4] > B[column * 4]) column = 1;
  if (B[8] > B[column * 4]) column = 2;
  const double d = B[column * 4] > 1e-300 ? B[column * 4] : 1e-300;
  const double norm = sqrt(d);
  double axis[3] = {B[column] / norm, B[3 + column] / norm, B[6 + column] / norm};
  if (sx * axis[0] + sy * axis[1] + sz * axis[2] < 0.0) { axis[0] = -axis[0]; axis[1] = -axis[1]; axis[2] = -axis[2]; }
  e[0] = axis[0] * angle; e[1] = axis[1] * angle; e[2] = axis[2] * angle;
}

static void matvec(const double* A, const double* x, int rows, int cols, double* y) {
  for (int i = 0; i < rows; ++i) {
    double s = 0.0;
    for (int j = 0; j < cols; ++j) s += A[i * cols + j] * x[j];
    y[i] = s;
  }
}

static void matvec_transposed(const double* A, const double* x, int rows, int cols, double* y) {
  /* y = Aᵀ x for A rows×cols */
  for (int j = 0; j < cols; ++j) y[j] = 0.0;
  for (int i = 0; i < rows; ++i) {
    const double xi = x[i];
    for (int j = 0; j < cols; ++j) y[j] += A[i * cols + j] * xi;
  }
}

static double dot(const double* a, const double* b, int count) {
  double s = 0.0;
  for (int i = 0; i < count; ++i) s += a[i] * b[i];
  return s;
}

/* OperationalSpaceServo.IntegrateError: ∫e dt after one tick (k directions), in place, with
   anti-windup: it stops while the torques saturate, and |Ω K_i ∫e| stays within the limit. */
static void integrate_error(int k, const double* Omega_Ki, const double* pinv, const double* limit, double rate,
                            const double* error, int saturated, double* integral) {
  if (saturated) return;
  double next[MDIR], acceleration[MDIR], bounded[MDIR];
  for (int i = 0; i < k; ++i) next[i] = integral[i] + error[i] / rate;
  matvec(Omega_Ki, next, k, k, acceleration);
  int clipped = 0;
  for (int i = 0; i < k; ++i) {
    bounded[i] = fmin(fmax(acceleration[i], -limit[i]), limit[i]);
    clipped |= bounded[i] != acceleration[i];
  }
  if (clipped) matvec(pinv, bounded, k, k, next);
  for (int i = 0; i < k; ++i) integral[i] = next[i];
}

/* Torque saturation as OperationalSpaceServo._saturated: returns 1 when Γ was clamped. */
static int saturate_torques(const double* lower, const double* upper, const double* middle, const double* half_range,
                            double* Gamma) {
  int over = 0;
  for (int i = 0; i < NV; ++i) over |= fabs(Gamma[i] - middle[i]) > half_range[i];
  if (!over) return 0;
  for (int i = 0; i < NV; ++i) Gamma[i] = fmin(fmax(Gamma[i], lower[i]), upper[i]);
  return 1;
}

/* The frames' kept rows of the servo terms T: the stacked J (MDIR×NV) and J̇v. */
static void stacked_terms(const double* T, double* J, double* Jdot_v) {
  int row = 0;
  for (int k = 0; k < NFRAMES; ++k) {
    const double* Jk = T + FRAME_OFFSET[k] + 12;
    const double* Ak = Jk + 6 * NV;
    for (int r = 0; r < FRAME_ROWS[k]; ++r, ++row) {
      const int s = FRAME_ROW[k][r];
      for (int j = 0; j < NV; ++j) J[row * NV + j] = Jk[s * NV + j];
      Jdot_v[row] = Ak[s];
    }
  }
}

/* Returns the status bits as OperationalSpaceServo._update composes them: 1 torque saturation,
   2 non-finite input met (Γ, F, the null-space force and ∫e not written), 4 the model's
   singularity bound acting (not with a non-finite state, as there), 8 contact lost (the speed
   guard acted). `integral` (MDIR, read and written in place) is used where P has integral_on;
   `dynamics` is not used (the augmented tick's). */
int opspace_servo_tick(const double* restrict P, const double* restrict x, const double* restrict desired_motion,
                       const double* restrict desired_wrench, const double* restrict measured_wrench,
                       const double* restrict model, double* restrict Gamma_out, double* restrict F_out,
                       double* restrict status_out, double* restrict null_out, double* restrict integral,
                       double* restrict dynamics) {
  (void)dynamics;
  for (int i = 0; i < NQ + NV; ++i)
    if (!isfinite(x[i])) { status_out[0] = 2.0; return 2; }
  double T[SERVO_TERMS];
  opspace_servo_terms(x, T);
  const double* v = x + NQ;
  const double k_vn = P[SP_null_space_damping];
  const int has_force = P[SP_has_force] != 0.0;
  const int integral_on = P[SP_integral_on] != 0.0;
  const int guard_count = (int)P[SP_guard_count];
  const double* Lambda = model + MD_Lambda;
  const double* Jbar = model + MD_Jbar;
  const double* p = model + MD_p;
  const double* N_T_g = model + MD_N_T_g;
  const double* N_T_A = model + MD_N_T_A;
  const double* N_T = model + MD_N_T;
  const int has_null_space = model[MD_has_null_space] != 0.0;
  const int bounded_bit = model[MD_bounded] != 0.0 ? 4 : 0;

  double J[MDIR * NV], Jdot_v[MDIR], error[MDIR], xdot_d[MDIR], xddot_d[MDIR], F_d[MDIR], F_s[MDIR];
  stacked_terms(T, J, Jdot_v);
  int row = 0;
  for (int k = 0; k < NFRAMES; ++k) {
    const double* R = T + FRAME_OFFSET[k];
    const double* position = R + 9;
    const double* d = desired_motion + 24 * k;
    double e6[6];
    rotation_error(d, R, e6);
    for (int i = 0; i < 3; ++i) e6[3 + i] = d[9 + i] - position[i];
    for (int r = 0; r < FRAME_ROWS[k]; ++r, ++row) {
      const int s = FRAME_ROW[k][r];
      error[row] = e6[s];
      xdot_d[row] = d[12 + s];
      xddot_d[row] = d[18 + s];
      F_d[row] = desired_wrench[6 * k + s];
      F_s[row] = measured_wrench[6 * k + s];
    }
  }
  double xdot[MDIR], F_star[MDIR], work[MDIR], F[MDIR], Gamma[NV];
  matvec(J, v, MDIR, NV, xdot);
  if (has_force) {
    /* Ω F*_m + Ω̄ F*_f with F*_f = −K_vf ẋ */
    double a[MDIR], b[MDIR], c[MDIR], dd[MDIR];
    matvec(P + SP_Omega, xddot_d, MDIR, MDIR, a);
    matvec(P + SP_Omega_Kp, error, MDIR, MDIR, b);
    matvec(P + SP_Omega_Kv, xdot_d, MDIR, MDIR, c);
    matvec(P + SP_damping, xdot, MDIR, MDIR, dd);
    for (int i = 0; i < MDIR; ++i) F_star[i] = a[i] + b[i] + c[i] - dd[i];
  } else {
    double a[MDIR], b[MDIR];
    for (int i = 0; i < MDIR; ++i) work[i] = xdot_d[i] - xdot[i];
    matvec(P + SP_Kp, error, MDIR, MDIR, a);
    matvec(P + SP_Kv, work, MDIR, MDIR, b);
    for (int i = 0; i < MDIR; ++i) F_star[i] = xddot_d[i] + a[i] + b[i];
  }
  if (integral_on) { /* + Ω K_i ∫e dt */
    double a[MDIR];
    matvec(P + SP_Omega_Ki, integral, MDIR, MDIR, a);
    for (int i = 0; i < MDIR; ++i) F_star[i] += a[i];
  }
  /* F = Λ̂ (F* − J̇v) + J̄ᵀ b + p̂: eq. (4) with μ̂ = J̄ᵀ b − Λ̂ J̇v */
  const double* b = T + SERVO_TERMS - NV;
  double Jbar_b[MDIR];
  for (int i = 0; i < MDIR; ++i) work[i] = F_star[i] - Jdot_v[i];
  matvec(Lambda, work, MDIR, MDIR, F);
  matvec_transposed(Jbar, b, NV, MDIR, Jbar_b);
  for (int i = 0; i < MDIR; ++i) F[i] = F[i] + Jbar_b[i] + p[i];
  int status = 0;
  if (has_force) {
    /* Ω̄ [F_d + K_f (F_d − F_s)], eq. (6) */
    double a[MDIR], c[MDIR], loop[MDIR];
    matvec(P + SP_Omega_bar_gain, F_d, MDIR, MDIR, a);
    matvec(P + SP_Omega_bar_Kf, F_s, MDIR, MDIR, c);
    for (int i = 0; i < MDIR; ++i) F[i] += a[i] - c[i];
    /* The speed guard of the force-controlled translations: OperationalSpaceServo._guarded. */
    for (int i = 0; i < MDIR; ++i) loop[i] = a[i] - c[i];
    const double* model_J = model + MD_J;
    const double* A_inv = model + MD_A_inv;
    for (int g = 0; g < guard_count; ++g) {
      const double* axis = P + SP_guard_axes + g * MDIR;
      const double acceleration = P[SP_guard_acceleration + g];
      const double setpoint = dot(axis, F_d, MDIR), reaction = dot(axis, F_s, MDIR);
      if (fabs(reaction) >= 0.5 * fabs(setpoint) && reaction * setpoint >= 0) continue; /* in contact */
      const double along_loop = dot(axis, loop, MDIR);
      const double push = along_loop - reaction;
      double J_axis[NV], A_inv_J_axis[NV], Lambda_axis[MDIR];
      matvec_transposed(model_J, axis, MDIR, NV, J_axis);
      matvec_transposed(A_inv, J_axis, NV, NV, A_inv_J_axis); /* J_axisᵀ A⁻¹ as numpy's row vector */
      if (fabs(push) * dot(A_inv_J_axis, J_axis, NV) <= acceleration) continue; /* slow enough */
      matvec(Lambda, axis, MDIR, MDIR, Lambda_axis);
      const double signed_acceleration = copysign(acceleration, push);
      for (int i = 0; i < MDIR; ++i)
        F[i] = F[i] + axis[i] * (reaction - along_loop) + Lambda_axis[i] * signed_acceleration;
      status = 8;
    }
  }
  matvec_transposed(J, F, MDIR, NV, Gamma); /* eq. (3) */
  double null_space[NV];
  for (int i = 0; i < NV; ++i) null_space[i] = 0.0;
  if (has_null_space) {
    /* N_T (g + b − k_vn A v), eq. (9), (10): with Jᵀ J̄ᵀ (b + g) above, all of b and g are
       compensated, also in the directions the singularity bound leaves to the null space. */
    double NAv[NV], NTb[NV];
    matvec(N_T_A, v, NV, NV, NAv);
    matvec(N_T, b, NV, NV, NTb);
    /* The null-space force output (the allocator's) is N_T (g − k_vn A v), as on Drake's path. */
    for (int i = 0; i < NV; ++i) {
      null_space[i] = N_T_g[i] - k_vn * NAv[i];
      Gamma[i] += null_space[i] + NTb[i];
    }
  }
  int saturated = 0;
  if (P[SP_saturate] != 0.0)
    saturated = saturate_torques(P + SP_torque_lower, P + SP_torque_upper, P + SP_torque_middle,
                                 P + SP_torque_half_range, Gamma);
  status |= saturated;
  double total = 0.0;
  for (int i = 0; i < NV; ++i) total += Gamma[i];
  for (int i = 0; i < MDIR; ++i) total += F[i];
  if (!isfinite(total)) { status_out[0] = (double)(2 | bounded_bit); return 2 | bounded_bit; }
  for (int i = 0; i < NV; ++i) Gamma_out[i] = Gamma[i];
  for (int i = 0; i < MDIR; ++i) F_out[i] = F[i];
  if (integral_on)
    integrate_error(MDIR, P + SP_Omega_Ki, P + SP_Omega_Ki_pinv, P + SP_integral_limit, P[SP_rate], error,
                    saturated, integral);
  double null_total = 0.0;
  for (int i = 0; i < NV; ++i) null_total += null_space[i];
  if (isfinite(null_total))
    for (int i = 0; i < NV; ++i) null_out[i] = null_space[i];
  status |= bounded_bit;
  status_out[0] = (double)status;
  return status;
}

/* F_L = Λ_L ẍ + μ_L + p_L: systems.operational_space.load_wrench, line by line. */
static void load_wrench(const double* M_O, const double* R, const double* omega, const double* acceleration,
                        const double* gravity, double* F) {
  double S[36], SM[36], M[36];
  for (int i = 0; i < 36; ++i) S[i] = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) S[6 * i + j] = S[6 * (i + 3) + j + 3] = R[3 * i + j];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      double s = 0.0;
      for (int k = 0; k < 6; ++k) s += S[6 * i + k] * M_O[6 * k + j];
      SM[6 * i + j] = s;
    }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      double s = 0.0;
      for (int k = 0; k < 6; ++k) s += SM[6 * i + k] * S[6 * j + k];
      M[6 * i + j] = s;
    }
  const double m = M[6 * 3 + 3];
  /* M[:3, 3:] = m [c]× */
  const double c[3] = {M[6 * 2 + 4] / m, M[6 * 0 + 5] / m, M[6 * 1 + 3] / m};
  matvec(M, acceleration, 6, 6, F);
  double I_omega[3], mg[3];
  for (int i = 0; i < 3; ++i) I_omega[i] = M[6 * i] * omega[0] + M[6 * i + 1] * omega[1] + M[6 * i + 2] * omega[2];
  for (int i = 0; i < 3; ++i) mg[i] = m * gravity[i];
  const double wIw[3] = {omega[1] * I_omega[2] - omega[2] * I_omega[1], omega[2] * I_omega[0] - omega[0] * I_omega[2],
                         omega[0] * I_omega[1] - omega[1] * I_omega[0]};
  const double cmg[3] = {c[1] * mg[2] - c[2] * mg[1], c[2] * mg[0] - c[0] * mg[2], c[0] * mg[1] - c[1] * mg[0]};
  const double wc[3] = {omega[1] * c[2] - omega[2] * c[1], omega[2] * c[0] - omega[0] * c[2],
                        omega[0] * c[1] - omega[1] * c[0]};
  const double wwc[3] = {omega[1] * wc[2] - omega[2] * wc[1], omega[2] * wc[0] - omega[0] * wc[2],
                         omega[0] * wc[1] - omega[1] * wc[0]};
  for (int i = 0; i < 3; ++i) F[i] += wIw[i] - cmg[i]; /* μ_L, p_L */
  for (int i = 0; i < 3; ++i) F[3 + i] += m * wwc[i] - mg[i];
}

/* The augmented object's tick: OperationalSpaceServo._control and _augmented_control, eq. (14),
   for NFRAMES effectors whose frames all have the object's MTASK directions (the servo checks
   that). Writes Γ, F⊕ (MTASK), the effectors' own dynamics a (MDIR), the null-space force and ∫e
   (MTASK, in place, where P has integral_on); the status bits as opspace_servo_tick's. The
   desired and measured wrenches are not used (an augmented object has no force control). */
int opspace_augmented_tick(const double* restrict P, const double* restrict x, const double* restrict desired_motion,
                           const double* restrict desired_wrench, const double* restrict measured_wrench,
                           const double* restrict model, double* restrict Gamma_out, double* restrict F_out,
                           double* restrict status_out, double* restrict null_out, double* restrict integral,
                           double* restrict dynamics) {
  (void)desired_wrench;
  (void)measured_wrench;
  if (!AUGMENTED_FRAMES) { status_out[0] = 2.0; return 2; }
  for (int i = 0; i < NQ + NV; ++i)
    if (!isfinite(x[i])) { status_out[0] = 2.0; return 2; }
  double T[SERVO_TERMS];
  opspace_servo_terms(x, T);
  const double* v = x + NQ;
  const double k_vn = P[AP_null_space_damping];
  const int integral_on = P[AP_integral_on] != 0.0;
  const double* Lambda = model + MD_Lambda;
  const double* Jbar = model + MD_Jbar;
  const double* p = model + MD_p;
  const double* N_T_g = model + MD_N_T_g;
  const double* N_T_A = model + MD_N_T_A;
  const double* N_T = model + MD_N_T;
  const int has_null_space = model[MD_has_null_space] != 0.0;
  const int bounded_bit = model[MD_bounded] != 0.0 ? 4 : 0;

  double J[MDIR * NV], Jdot_v[MDIR];
  stacked_terms(T, J, Jdot_v);
  /* The object's error and reference: frame 0 (the object's point O through the first grasp). */
  const double* R_WO = T + FRAME_OFFSET[0];
  const double* p_WO = R_WO + 9;
  const double* J_WO = p_WO + 3;
  double e6[6], error[MTASK], xdot_d[MTASK], xddot_d[MTASK], xdot[MTASK], F_star[MTASK], work[MTASK];
  rotation_error(desired_motion, R_WO, e6);
  for (int i = 0; i < 3; ++i) e6[3 + i] = desired_motion[9 + i] - p_WO[i];
  for (int r = 0; r < MTASK; ++r) {
    const int s = FRAME_ROW[0][r];
    error[r] = e6[s];
    xdot_d[r] = desired_motion[12 + s];
    xddot_d[r] = desired_motion[18 + s];
  }
  matvec(J, v, MTASK, NV, xdot); /* the object's velocity, through the first grasp */
  {
    double a[MTASK], b[MTASK];
    for (int i = 0; i < MTASK; ++i) work[i] = xdot_d[i] - xdot[i];
    matvec(P + AP_Kp, error, MTASK, MTASK, a);
    matvec(P + AP_Kv, work, MTASK, MTASK, b);
    for (int i = 0; i < MTASK; ++i) F_star[i] = xddot_d[i] + a[i] + b[i];
  }
  if (integral_on) { /* + Ω K_i ∫e dt */
    double a[MTASK];
    matvec(P + AP_Omega_Ki, integral, MTASK, MTASK, a);
    for (int i = 0; i < MTASK; ++i) F_star[i] += a[i];
  }
  /* a = Λ̂ (F* ⊗ 1_N − J̇v) + J̄ᵀ b + p̂: each effector's own dynamics a_i; F⊕ = Σ_i a_i (+ F_L) */
  const double* b = T + SERVO_TERMS - NV;
  double tiled[MDIR], a[MDIR], Jbar_b[MDIR], F_plus[MTASK], Gamma[NV];
  for (int i = 0; i < MDIR; ++i) tiled[i] = F_star[i % MTASK] - Jdot_v[i];
  matvec(Lambda, tiled, MDIR, MDIR, a);
  matvec_transposed(Jbar, b, NV, MDIR, Jbar_b);
  for (int i = 0; i < MDIR; ++i) a[i] = a[i] + Jbar_b[i] + p[i];
  for (int r = 0; r < MTASK; ++r) {
    double s = 0.0;
    for (int k = 0; k < NFRAMES; ++k) s += a[k * MTASK + r];
    F_plus[r] = s;
  }
  matvec_transposed(J, a, MDIR, NV, Gamma);
  if (P[AP_has_load] != 0.0) {
    /* The load F_L = Λ_L F* + μ_L + p_L (eq. 14), through the first effector. */
    double omega[3], star[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, F_load6[6], F_load[MTASK], G_load[NV];
    matvec(J_WO, v, 3, NV, omega);
    for (int r = 0; r < MTASK; ++r) star[FRAME_ROW[0][r]] = F_star[r];
    load_wrench(P + AP_load_inertia, R_WO, omega, star, P + AP_gravity, F_load6);
    for (int r = 0; r < MTASK; ++r) F_load[r] = F_load6[FRAME_ROW[0][r]];
    for (int r = 0; r < MTASK; ++r) F_plus[r] += F_load[r];
    matvec_transposed(J, F_load, MTASK, NV, G_load);
    for (int i = 0; i < NV; ++i) Gamma[i] += G_load[i];
  }
  double null_space[NV];
  for (int i = 0; i < NV; ++i) null_space[i] = 0.0;
  if (has_null_space) {
    /* N_T (g + b − k_vn A v), eq. (9), (10), as in opspace_servo_tick */
    double NAv[NV], NTb[NV];
    matvec(N_T_A, v, NV, NV, NAv);
    matvec(N_T, b, NV, NV, NTb);
    for (int i = 0; i < NV; ++i) {
      null_space[i] = N_T_g[i] - k_vn * NAv[i];
      Gamma[i] += null_space[i] + NTb[i];
    }
  }
  int saturated = 0;
  if (P[AP_saturate] != 0.0)
    saturated = saturate_torques(P + AP_torque_lower, P + AP_torque_upper, P + AP_torque_middle,
                                 P + AP_torque_half_range, Gamma);
  double total = 0.0;
  for (int i = 0; i < NV; ++i) total += Gamma[i];
  for (int i = 0; i < MTASK; ++i) total += F_plus[i];
  if (!isfinite(total)) { status_out[0] = (double)(2 | bounded_bit); return 2 | bounded_bit; }
  for (int i = 0; i < NV; ++i) Gamma_out[i] = Gamma[i];
  for (int i = 0; i < MTASK; ++i) F_out[i] = F_plus[i];
  for (int i = 0; i < MDIR; ++i) dynamics[i] = a[i];
  if (integral_on)
    integrate_error(MTASK, P + AP_Omega_Ki, P + AP_Omega_Ki_pinv, P + AP_integral_limit, P[AP_rate], error,
                    saturated, integral);
  double null_total = 0.0;
  for (int i = 0; i < NV; ++i) null_total += null_space[i];
  if (isfinite(null_total))
    for (int i = 0; i < NV; ++i) null_out[i] = null_space[i];
  const int status = saturated | bounded_bit;
  status_out[0] = (double)status;
  return status;
}
"""

_ESTIMATOR = r"""
/* ---- the estimator's low-rate model: systems.operational_space.operational_space_model ---- */

/* Cyclic Jacobi eigen-decomposition of the symmetric k×k matrix S (destroyed): S = V diag(w) Vᵀ. */
static void symmetric_eigen(int k, double* S, double* w, double* V) {
  for (int i = 0; i < k * k; ++i) V[i] = (i % (k + 1) == 0) ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 60; ++sweep) {
    double off = 0.0, total = 0.0;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        const double value = S[i * k + j] * S[i * k + j];
        total += value;
        if (i != j) off += value;
      }
    if (off <= 1e-36 * total) break;
    for (int p = 0; p < k - 1; ++p)
      for (int q = p + 1; q < k; ++q) {
        const double apq = S[p * k + q];
        if (apq == 0.0) continue;
        const double theta = (S[q * k + q] - S[p * k + p]) / (2.0 * apq);
        const double t = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
        const double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
        for (int r = 0; r < k; ++r) { /* columns p, q */
          const double sp = S[r * k + p], sq = S[r * k + q];
          S[r * k + p] = c * sp - s * sq;
          S[r * k + q] = s * sp + c * sq;
        }
        for (int r = 0; r < k; ++r) { /* rows p, q */
          const double sp = S[p * k + r], sq = S[q * k + r];
          S[p * k + r] = c * sp - s * sq;
          S[q * k + r] = s * sp + c * sq;
        }
        S[p * k + q] = S[q * k + p] = 0.0;
        for (int r = 0; r < k; ++r) {
          const double vp = V[r * k + p], vq = V[r * k + q];
          V[r * k + p] = c * vp - s * vq;
          V[r * k + q] = s * vp + c * vq;
        }
      }
  }
  for (int i = 0; i < k; ++i) w[i] = S[i * k + i];
}

/* Inverse of the symmetric positive definite n×n A through its Cholesky factor; returns 0 when A
   is not positive definite (then the caller falls back). */
static int spd_inverse(const double* A, double* inverse) {
  double L[NV * NV];
  for (int i = 0; i < NV * NV; ++i) L[i] = 0.0;
  for (int j = 0; j < NV; ++j) {
    double d = A[j * NV + j];
    for (int k = 0; k < j; ++k) d -= L[j * NV + k] * L[j * NV + k];
    if (!(d > 0.0)) return 0;
    const double ljj = sqrt(d);
    L[j * NV + j] = ljj;
    for (int i = j + 1; i < NV; ++i) {
      double s = A[i * NV + j];
      for (int k = 0; k < j; ++k) s -= L[i * NV + k] * L[j * NV + k];
      L[i * NV + j] = s / ljj;
    }
  }
  /* inverse = L⁻ᵀ L⁻¹: solve column by column */
  for (int c = 0; c < NV; ++c) {
    double y[NV];
    for (int i = 0; i < NV; ++i) {
      double s = (i == c) ? 1.0 : 0.0;
      for (int k = 0; k < i; ++k) s -= L[i * NV + k] * y[k];
      y[i] = s / L[i * NV + i];
    }
    for (int i = NV - 1; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < NV; ++k) s -= L[k * NV + i] * inverse[k * NV + c];
      inverse[i * NV + c] = s / L[i * NV + i];
    }
  }
  return 1;
}

/* The model of operational_space_model at the positions x[0:NQ]; out: A, A_inv, J, Lambda, Jbar,
   N_T (n², n², m n, m², n m, n²), g, p, N_T_g (n, m, n), N_T_A (n²), has_null_space, sigma_min,
   bounded. D: the row scale (L for rotational rows, 1 for translational ones), so that the bound
   acts on Λ_s⁻¹ = D J A⁻¹ Jᵀ D in 1/kg and Λ = D Λ_s D. Returns 0 when A is not positive definite
   (nothing meaningful written). */
int opspace_estimator_model(const double* restrict x, double epsilon, const double* restrict D,
                            double* restrict out) {
  double T[NV * NV + NV + NFRAMES * 6 * NV];
  opspace_estimator_terms(x, T);
  double* A = out;
  double* A_inv = A + NV * NV;
  double* J = A_inv + NV * NV;
  double* Lambda = J + MDIR * NV;
  double* Jbar = Lambda + MDIR * MDIR;
  double* N_T = Jbar + NV * MDIR;
  double* g = N_T + NV * NV;
  double* p = g + NV;
  double* N_T_g = p + MDIR;
  double* N_T_A = N_T_g + NV;
  double* flags = N_T_A + NV * NV;
  for (int i = 0; i < NV * NV; ++i) A[i] = T[i];
  for (int i = 0; i < NV; ++i) g[i] = T[NV * NV + i];
  int row = 0;
  for (int k = 0; k < NFRAMES; ++k)
    for (int r = 0; r < FRAME_ROWS[k]; ++r, ++row)
      for (int j = 0; j < NV; ++j) J[row * NV + j] = T[NV * NV + NV + 6 * NV * k + NV * FRAME_ROW[k][r] + j];
  double raw[NV * NV];
  if (!spd_inverse(A, raw)) return 0;
  for (int i = 0; i < NV; ++i)
    for (int j = 0; j < NV; ++j) A_inv[i * NV + j] = 0.5 * (raw[i * NV + j] + raw[j * NV + i]);
  /* Λ⁻¹ = J A⁻¹ Jᵀ, symmetrized, eq. (7) */
  double JAi[MDIR * NV], S[MDIR * MDIR], Lambda_inv[MDIR * MDIR];
  for (int i = 0; i < MDIR; ++i)
    for (int j = 0; j < NV; ++j) {
      double s = 0.0;
      for (int k = 0; k < NV; ++k) s += J[i * NV + k] * A_inv[k * NV + j];
      JAi[i * NV + j] = s;
    }
  for (int i = 0; i < MDIR; ++i)
    for (int j = 0; j < MDIR; ++j) {
      double s = 0.0;
      for (int k = 0; k < NV; ++k) s += JAi[i * NV + k] * J[j * NV + k];
      Lambda_inv[i * MDIR + j] = s;
    }
  for (int i = 0; i < MDIR; ++i)
    for (int j = 0; j < MDIR; ++j)
      S[i * MDIR + j] = 0.5 * D[i] * D[j] * (Lambda_inv[i * MDIR + j] + Lambda_inv[j * MDIR + i]);
  /* bounded_inverse of the scaled Λ_s⁻¹: 1/σ for σ ≥ ε, σ/ε² below; Λ = D Λ_s D */
  double w[MDIR], U[MDIR * MDIR], f[MDIR];
  symmetric_eigen(MDIR, S, w, U);
  double sigma_min = w[0];
  for (int i = 1; i < MDIR; ++i) sigma_min = w[i] < sigma_min ? w[i] : sigma_min;
  for (int i = 0; i < MDIR; ++i) {
    const double sigma = w[i] > 0.0 ? w[i] : 0.0;
    f[i] = sigma >= epsilon ? 1.0 / (sigma > epsilon ? sigma : epsilon) : sigma / (epsilon * epsilon);
  }
  for (int i = 0; i < MDIR; ++i)
    for (int j = 0; j < MDIR; ++j) {
      double s = 0.0;
      for (int k = 0; k < MDIR; ++k) s += U[i * MDIR + k] * f[k] * U[j * MDIR + k];
      Lambda[i * MDIR + j] = D[i] * s * D[j];
    }
  /* J̄ = A⁻¹ Jᵀ Λ, eq. (8): (J A⁻¹)ᵀ Λ, A⁻¹ symmetric */
  for (int i = 0; i < NV; ++i)
    for (int j = 0; j < MDIR; ++j) {
      double s = 0.0;
      for (int k = 0; k < MDIR; ++k) s += JAi[k * NV + i] * Lambda[k * MDIR + j];
      Jbar[i * MDIR + j] = s;
    }
  /* N_T = I − Jᵀ J̄ᵀ, eq. (9) */
  for (int i = 0; i < NV; ++i)
    for (int j = 0; j < NV; ++j) {
      double s = 0.0;
      for (int k = 0; k < MDIR; ++k) s += J[k * NV + i] * Jbar[j * MDIR + k];
      N_T[i * NV + j] = (i == j ? 1.0 : 0.0) - s;
    }
  /* p = J̄ᵀ g */
  for (int j = 0; j < MDIR; ++j) {
    double s = 0.0;
    for (int i = 0; i < NV; ++i) s += Jbar[i * MDIR + j] * g[i];
    p[j] = s;
  }
  const int bounded = sigma_min < epsilon;
  const int has_null_space = NV > MDIR || bounded;
  for (int i = 0; i < NV; ++i) {
    double s = 0.0;
    for (int k = 0; k < NV; ++k) s += N_T[i * NV + k] * g[k];
    N_T_g[i] = has_null_space ? s : 0.0;
    for (int j = 0; j < NV; ++j) {
      double t = 0.0;
      for (int k = 0; k < NV; ++k) t += N_T[i * NV + k] * A[k * NV + j];
      N_T_A[i * NV + j] = has_null_space ? t : 0.0;
    }
  }
  flags[0] = has_null_space;
  flags[1] = sigma_min;
  flags[2] = bounded;
  return 1;
}
"""


_MODULE = r"""
/* ---- a CPython module over the tick, when compiled with -DOPSPACE_PYTHON_MODULE: the arrays
   are read through the buffer protocol (no copies, no ctypes conversions) and Γ, F and the status
   are written straight into the buffers given (the servo's discrete state). */
#ifdef OPSPACE_PYTHON_MODULE
static int opspace_buffer(PyObject* object, Py_buffer* view, int writable, Py_ssize_t count) {
  if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) < 0)
    return 0;
  const char* format = view->format ? view->format : "B";
  if (format[0] == '<' || format[0] == '=' || format[0] == '@') ++format;
  if (view->itemsize != 8 || strcmp(format, "d") != 0 || view->len != count * 8) {
    PyBuffer_Release(view);
    PyErr_Format(PyExc_ValueError, "opspace kernel: expected %zd contiguous float64 values", count);
    return 0;
  }
  return 1;
}

typedef int (*opspace_tick_function)(const double*, const double*, const double*, const double*, const double*,
                                     const double*, double*, double*, double*, double*, double*, double*);

/* The 12 arrays of a tick function, checked against their sizes (writable from the 7th on). */
static PyObject* opspace_call(opspace_tick_function function, const Py_ssize_t* counts, PyObject* const* args,
                              Py_ssize_t nargs, const char* usage) {
  if (nargs != 12) {
    PyErr_SetString(PyExc_TypeError, usage);
    return NULL;
  }
  Py_buffer views[12];
  for (int i = 0; i < 12; ++i)
    if (!opspace_buffer(args[i], &views[i], i >= 6, counts[i])) {
      for (int j = 0; j < i; ++j) PyBuffer_Release(&views[j]);
      return NULL;
    }
  const int status = function(views[0].buf, views[1].buf, views[2].buf, views[3].buf, views[4].buf, views[5].buf,
                              views[6].buf, views[7].buf, views[8].buf, views[9].buf, views[10].buf, views[11].buf);
  for (int i = 0; i < 12; ++i) PyBuffer_Release(&views[i]);
  return PyLong_FromLong(status);
}

static PyObject* opspace_py_tick(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  (void)self;
  static const Py_ssize_t counts[12] = {SP_SIZE, NQ + NV, 24 * NFRAMES, 6 * NFRAMES, 6 * NFRAMES, MD_SIZE,
                                        NV, MDIR, 1, NV, MDIR, MDIR};
  return opspace_call(opspace_servo_tick, counts, args, nargs,
                      "tick(parameters, x, desired_motion, desired_wrench, measured_wrench, model, Gamma, F, "
                      "status, null_space_force, integral, effector_dynamics) takes 12 arrays");
}

static PyObject* opspace_py_augmented_tick(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  (void)self;
  static const Py_ssize_t counts[12] = {AP_SIZE, NQ + NV, 24, 6, 6, MD_SIZE, NV, MTASK, 1, NV, MTASK, MDIR};
  return opspace_call(opspace_augmented_tick, counts, args, nargs,
                      "augmented_tick(parameters, x, desired_motion, desired_wrench, measured_wrench, model, "
                      "Gamma, F, status, null_space_force, integral, effector_dynamics) takes 12 arrays");
}

static PyMethodDef opspace_methods[] = {
    {"tick", (PyCFunction)(void (*)(void))opspace_py_tick, METH_FASTCALL, "the servo tick (opspace_servo_tick)"},
    {"augmented_tick", (PyCFunction)(void (*)(void))opspace_py_augmented_tick, METH_FASTCALL,
     "the augmented object's servo tick (opspace_augmented_tick)"},
    {NULL, NULL, 0, NULL}};
static struct PyModuleDef opspace_module = {PyModuleDef_HEAD_INIT, OPSPACE_MODULE_NAME, NULL, -1, opspace_methods,
                                            NULL, NULL, NULL, NULL};
PyMODINIT_FUNC OPSPACE_MODULE_INIT(void) { return PyModule_Create(&opspace_module); }
#endif
"""


def estimator_model_size(model) -> int:
    n, m = model.num_velocities, model.num_directions
    return 4 * n * n + 2 * m * n + m * m + 2 * n + m + 3


def kernel_source(dynamics, module_name: str = "opspace_kernel") -> str:
    """The whole C translation unit of a SymbolicDynamics (see the module docstring); compiled
    with -DOPSPACE_PYTHON_MODULE it is also the CPython extension module `module_name`."""
    model, graph = dynamics.model, dynamics.graph
    nv = model.num_velocities
    servo_outputs, offsets = [], []
    offset = 0
    for frame in dynamics.frames:
        offsets.append(offset)
        servo_outputs += [frame["R"], frame["p"], frame["J"], frame["Jdot_v"]]
        offset += 9 + 3 + 6 * nv + 6
    servo_outputs.append(dynamics.b)
    estimator_outputs = [dynamics.A, dynamics.g] + [frame["J"] for frame in dynamics.frames]
    rows = [list(f.rows) for f in model.frames]
    width = max(len(r) for r in rows)
    augmented = all(r == rows[0] for r in rows)  # every frame with the same directions: an object's
    row_table = ", ".join("{" + ", ".join(str(r) for r in (rs + [0] * (width - len(rs)))) + "}" for rs in rows)
    header = [
        f"/* Generated by opspace (code version {CODE_VERSION}) from the MultibodyPlant's tree, fingerprint",
        f"   {model.fingerprint()}. Bodies: {', '.join(b.name for b in model.bodies)}. */",
        "#ifdef OPSPACE_PYTHON_MODULE",
        "#define PY_SSIZE_T_CLEAN",
        "#include <Python.h>",
        "#endif",
        "#include <math.h>",
        "#include <string.h>",
        f"#define NQ {model.num_positions}",
        f"#define NV {nv}",
        f"#define MDIR {model.num_directions}",
        "#define OPSPACE_PI 3.14159265358979323846",
        f"#define NFRAMES {len(model.frames)}",
        f"#define SERVO_TERMS {servo_terms_size(model)}",
        f"#define MTASK {len(rows[0])}",
        f"#define AUGMENTED_FRAMES {int(augmented)}",
        *_offsets("SP", parameter_layout(model.num_directions, nv)),
        *_offsets("AP", augmented_parameter_layout(len(rows[0]), nv)),
        *_offsets("MD", model_layout(model.num_directions, nv)),
        f'#define OPSPACE_MODULE_NAME "{module_name}"',
        f"#define OPSPACE_MODULE_INIT PyInit_{module_name}",
        f"static const int FRAME_OFFSET[NFRAMES] = {{{', '.join(str(o) for o in offsets)}}};",
        f"static const int FRAME_ROWS[NFRAMES] = {{{', '.join(str(len(r)) for r in rows)}}};",
        f"static const int FRAME_ROW[NFRAMES][{width}] = {{{row_table}}};",
        f"int opspace_code_version(void) {{ return {CODE_VERSION}; }}",
        "",
    ]
    return "\n".join(
        header
        + [
            c_function(graph, "opspace_servo_terms", servo_outputs),
            "",
            c_function(graph, "opspace_estimator_terms", estimator_outputs),
            _TICK,
            _ESTIMATOR,
            _MODULE,
        ]
    )

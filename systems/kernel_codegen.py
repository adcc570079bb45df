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
  mode) on those terms, torque saturation and the non-finite checks: it reads the state, the
  desired motion and wrenches and the estimator's model, and writes Γ, F and the status, holding
  the last Γ and F (not writing them) when anything is non-finite. Its gains and limits come in a
  parameter block (`servo_parameters`), so one compiled model serves any servo configuration.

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
CODE_VERSION = 3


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
        ("torque_lower", n),
        ("torque_upper", n),
        ("torque_middle", n),
        ("torque_half_range", n),
        ("null_space_damping", 1),
        ("has_force", 1),
        ("saturate", 1),
    ]


def model_layout(m: int, n: int) -> list[tuple[str, int]]:
    """The estimator's model as the tick reads it (doubles), in this order."""
    return [
        ("Lambda", m * m),
        ("Jbar", n * m),
        ("p", m),
        ("N_T_g", n),
        ("N_T_A", n * n),
        ("N_T", n * n),
        ("has_null_space", 1),
        ("bounded", 1),
    ]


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

/* Returns the status bits as OperationalSpaceServo._update composes them: 1 torque saturation,
   2 non-finite input met (Γ, F and the null-space force not written), 4 the model's singularity
   bound acting (not with a non-finite state, as there). */
int opspace_servo_tick(const double* restrict P, const double* restrict x, const double* restrict desired_motion,
                       const double* restrict desired_wrench, const double* restrict measured_wrench,
                       const double* restrict model, double* restrict Gamma_out, double* restrict F_out,
                       double* restrict status_out, double* restrict null_out) {
  for (int i = 0; i < NQ + NV; ++i)
    if (!isfinite(x[i])) { status_out[0] = 2.0; return 2; }
  double T[SERVO_TERMS];
  opspace_servo_terms(x, T);
  const double* v = x + NQ;
  const double* Kp = P;
  const double* Kv = Kp + MDIR * MDIR;
  const double* Omega = Kv + MDIR * MDIR;
  const double* Omega_Kp = Omega + MDIR * MDIR;
  const double* Omega_Kv = Omega_Kp + MDIR * MDIR;
  const double* damping = Omega_Kv + MDIR * MDIR;
  const double* Omega_bar_gain = damping + MDIR * MDIR;
  const double* Omega_bar_Kf = Omega_bar_gain + MDIR * MDIR;
  const double* lower = Omega_bar_Kf + MDIR * MDIR;
  const double* upper = lower + NV;
  const double* middle = upper + NV;
  const double* half_range = middle + NV;
  const double k_vn = half_range[NV];
  const int has_force = half_range[NV + 1] != 0.0;
  const int saturate = half_range[NV + 2] != 0.0;
  const double* Lambda = model;
  const double* Jbar = Lambda + MDIR * MDIR;
  const double* p = Jbar + NV * MDIR;
  const double* N_T_g = p + MDIR;
  const double* N_T_A = N_T_g + NV;
  const double* N_T = N_T_A + NV * NV;
  const int has_null_space = N_T[NV * NV] != 0.0;
  const int bounded_bit = N_T[NV * NV + 1] != 0.0 ? 4 : 0;

  double J[MDIR * NV], Jdot_v[MDIR], error[MDIR], xdot_d[MDIR], xddot_d[MDIR], F_d[MDIR], F_s[MDIR];
  int row = 0;
  for (int k = 0; k < NFRAMES; ++k) {
    const double* R = T + FRAME_OFFSET[k];
    const double* position = R + 9;
    const double* Jk = position + 3;
    const double* Ak = Jk + 6 * NV;
    const double* d = desired_motion + 24 * k;
    double e6[6];
    rotation_error(d, R, e6);
    for (int i = 0; i < 3; ++i) e6[3 + i] = d[9 + i] - position[i];
    for (int r = 0; r < FRAME_ROWS[k]; ++r, ++row) {
      const int s = FRAME_ROW[k][r];
      for (int j = 0; j < NV; ++j) J[row * NV + j] = Jk[s * NV + j];
      Jdot_v[row] = Ak[s];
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
    matvec(Omega, xddot_d, MDIR, MDIR, a);
    matvec(Omega_Kp, error, MDIR, MDIR, b);
    matvec(Omega_Kv, xdot_d, MDIR, MDIR, c);
    matvec(damping, xdot, MDIR, MDIR, dd);
    for (int i = 0; i < MDIR; ++i) F_star[i] = a[i] + b[i] + c[i] - dd[i];
  } else {
    double a[MDIR], b[MDIR];
    for (int i = 0; i < MDIR; ++i) work[i] = xdot_d[i] - xdot[i];
    matvec(Kp, error, MDIR, MDIR, a);
    matvec(Kv, work, MDIR, MDIR, b);
    for (int i = 0; i < MDIR; ++i) F_star[i] = xddot_d[i] + a[i] + b[i];
  }
  /* F = Λ̂ (F* − J̇v) + J̄ᵀ b + p̂: eq. (4) with μ̂ = J̄ᵀ b − Λ̂ J̇v */
  const double* b = T + SERVO_TERMS - NV;
  double Jbar_b[MDIR];
  for (int i = 0; i < MDIR; ++i) work[i] = F_star[i] - Jdot_v[i];
  matvec(Lambda, work, MDIR, MDIR, F);
  matvec_transposed(Jbar, b, NV, MDIR, Jbar_b);
  for (int i = 0; i < MDIR; ++i) F[i] = F[i] + Jbar_b[i] + p[i];
  if (has_force) {
    /* Ω̄ [F_d + K_f (F_d − F_s)], eq. (6) */
    double a[MDIR], c[MDIR];
    matvec(Omega_bar_gain, F_d, MDIR, MDIR, a);
    matvec(Omega_bar_Kf, F_s, MDIR, MDIR, c);
    for (int i = 0; i < MDIR; ++i) F[i] += a[i] - c[i];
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
  int status = 0;
  if (saturate) {
    int over = 0;
    for (int i = 0; i < NV; ++i) over |= fabs(Gamma[i] - middle[i]) > half_range[i];
    if (over) {
      status = 1;
      for (int i = 0; i < NV; ++i) Gamma[i] = fmin(fmax(Gamma[i], lower[i]), upper[i]);
    }
  }
  double total = 0.0;
  for (int i = 0; i < NV; ++i) total += Gamma[i];
  for (int i = 0; i < MDIR; ++i) total += F[i];
  if (!isfinite(total)) { status_out[0] = (double)(2 | bounded_bit); return 2 | bounded_bit; }
  for (int i = 0; i < NV; ++i) Gamma_out[i] = Gamma[i];
  for (int i = 0; i < MDIR; ++i) F_out[i] = F[i];
  double null_total = 0.0;
  for (int i = 0; i < NV; ++i) null_total += null_space[i];
  if (isfinite(null_total))
    for (int i = 0; i < NV; ++i) null_out[i] = null_space[i];
  status |= bounded_bit;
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

static PyObject* opspace_py_tick(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  (void)self;
  static const Py_ssize_t counts[10] = {PARAMETER_SIZE, NQ + NV, 24 * NFRAMES, 6 * NFRAMES, 6 * NFRAMES,
                                        MODEL_SIZE, NV, MDIR, 1, NV};
  if (nargs != 10) {
    PyErr_SetString(PyExc_TypeError, "tick(parameters, x, desired_motion, desired_wrench, measured_wrench, "
                                     "model, Gamma, F, status, null_space_force) takes 10 arrays");
    return NULL;
  }
  Py_buffer views[10];
  for (int i = 0; i < 10; ++i)
    if (!opspace_buffer(args[i], &views[i], i >= 6, counts[i])) {
      for (int j = 0; j < i; ++j) PyBuffer_Release(&views[j]);
      return NULL;
    }
  const int status = opspace_servo_tick(views[0].buf, views[1].buf, views[2].buf, views[3].buf, views[4].buf,
                                        views[5].buf, views[6].buf, views[7].buf, views[8].buf, views[9].buf);
  for (int i = 0; i < 10; ++i) PyBuffer_Release(&views[i]);
  return PyLong_FromLong(status);
}

static PyMethodDef opspace_methods[] = {
    {"tick", (PyCFunction)(void (*)(void))opspace_py_tick, METH_FASTCALL, "the servo tick (opspace_servo_tick)"},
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
        f"#define PARAMETER_SIZE {sum(size for _, size in parameter_layout(model.num_directions, nv))}",
        f"#define MODEL_SIZE {sum(size for _, size in model_layout(model.num_directions, nv))}",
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

"""Compiled per-tick kernels: derive, compile with the system C compiler, cache, load.

`load_kernel(plant, frames)` returns a `CompiledKernel` for a controller plant and its operational
frames, or None (logged) where none can be had: no C compiler, a joint type the recursions do not
cover, a failed compilation. Callers then keep Drake's own evaluation, which stays the reference
the kernels are tested against.

* **One source of truth.** The kernel is generated from the plant the caller passes, read by
  `TreeModel.from_plant` (joints, frames, axes, spatial inertias, reflected inertias, gravity), then
  derived as closed forms (`derive_dynamics`) and emitted as C (`systems/kernel_codegen.py`).
* **Cache.** The shared object is stored under `$OPSPACE_CACHE_DIR`, else
  `$XDG_CACHE_HOME/opspace/kernels`, else `~/.cache/opspace/kernels`, named by a hash of the
  model's fingerprint (every number the kernel uses, exactly), the code generator's sources and the
  compiler flags (not the compiler: any C compiler's object serves). It is written atomically
  (compiled to a temporary name in the same directory, then renamed), so concurrent processes
  never load a partial file. A cached kernel costs one `dlopen`: no derivation, no compilation.
* **Compiler.** `$CC` or `cc`, `-O2 -shared -fPIC` and nothing else (no fast-math: the kernels
  keep IEEE semantics, so their results equal Drake's to round-off and `isfinite` works). No
  Python dependency beyond the standard library (ctypes).
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import hashlib
import importlib.machinery
import importlib.util
import logging
import os
import pathlib
import shlex
import shutil
import subprocess
import sysconfig
import tempfile
import time

import numpy as np

from opspace.systems import expression_graph, kernel_codegen, recursive_dynamics, symbolic_kinematics
from opspace.systems.recursive_dynamics import TreeModel, UnsupportedModel

LOG = logging.getLogger("opspace.kernels")

COMPILE_FLAGS = ("-O2", "-shared", "-fPIC")
COMPILED_SETTINGS = ("auto", "never")  # not "off": YAML reads that as false


def cache_directory() -> pathlib.Path:
    if os.environ.get("OPSPACE_CACHE_DIR"):
        return pathlib.Path(os.environ["OPSPACE_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return pathlib.Path(base) / "opspace" / "kernels"


def compiler_command() -> list[str] | None:
    """The C compiler command ($CC or cc), or None when it is not on the PATH."""
    command = shlex.split(os.environ.get("CC", "cc")) or ["cc"]
    path = shutil.which(command[0])
    return None if path is None else [path] + command[1:]


def python_module_flags() -> list[str]:
    """Flags that also make the kernel a CPython extension module (its tick then reads numpy
    arrays through the buffer protocol, without ctypes' per-argument conversions), or [] when
    this Python's headers are not installed (the ctypes functions serve alone)."""
    include = sysconfig.get_paths().get("include")
    if not include or not os.path.exists(os.path.join(include, "Python.h")):
        return []
    return ["-DOPSPACE_PYTHON_MODULE", f"-I{include}"]


@functools.cache
def _generator_hash() -> str:
    digest = hashlib.sha256()
    for module in (kernel_codegen, recursive_dynamics, symbolic_kinematics, expression_graph):
        digest.update(pathlib.Path(module.__file__).read_bytes())
    return digest.hexdigest()


@dataclasses.dataclass
class KernelBuild:
    """How a kernel was obtained: from the cache, or derived and compiled (with the timings, s)."""

    path: pathlib.Path
    cached: bool
    derivation_seconds: float = 0.0
    emission_seconds: float = 0.0
    compilation_seconds: float = 0.0
    servo_operations: int = 0
    estimator_operations: int = 0

    @property
    def total_seconds(self) -> float:
        return self.derivation_seconds + self.emission_seconds + self.compilation_seconds


class CompiledKernel:
    """The compiled terms and servo law of one controller model.

    Attributes:
        model: the TreeModel it was generated from.
        build: how it was obtained.
    """

    def __init__(self, model: TreeModel, library: ctypes.CDLL, build: KernelBuild, module=None):
        self.model = model
        self.build = build
        self._library = library
        self.module = module  # the CPython extension module over the same object, or None
        pointer = ctypes.c_void_p
        self._servo_terms = library.opspace_servo_terms
        self._servo_terms.argtypes = [pointer, pointer]
        self._servo_terms.restype = None
        self._estimator_terms = library.opspace_estimator_terms
        self._estimator_terms.argtypes = [pointer, pointer]
        self._estimator_terms.restype = None
        self._estimator_model = library.opspace_estimator_model
        self._estimator_model.argtypes = [pointer, ctypes.c_double, pointer, pointer]
        self._estimator_model.restype = ctypes.c_int
        self._model_out = np.empty(kernel_codegen.estimator_model_size(model))
        self._model_address = self._model_out.ctypes.data
        self._row_scale = np.ones(model.num_directions)
        self._row_scale_address = self._row_scale.ctypes.data
        n, m = model.num_velocities, model.num_directions
        self._model_fields = []
        offset = 0
        for name, shape in (
            ("A", (n, n)),
            ("A_inv", (n, n)),
            ("J", (m, n)),
            ("Lambda", (m, m)),
            ("Jbar", (n, m)),
            ("N_T", (n, n)),
            ("g", (n,)),
            ("p", (m,)),
            ("N_T_g", (n,)),
            ("N_T_A", (n, n)),
        ):
            size = shape[0] * (shape[1] if len(shape) > 1 else 1)
            self._model_fields.append((name, slice(offset, offset + size), shape))
            offset += size
        self._model_flags = offset  # has_null_space, min_singular_value, bounded
        self.tick_function = library.opspace_servo_tick
        self.tick_function.argtypes = [pointer] * 12
        self.tick_function.restype = ctypes.c_int
        self.augmented_tick_function = library.opspace_augmented_tick
        self.augmented_tick_function.argtypes = [pointer] * 12
        self.augmented_tick_function.restype = ctypes.c_int
        self.servo_terms_size = kernel_codegen.servo_terms_size(model)
        self.estimator_terms_size = kernel_codegen.estimator_terms_size(model)
        nv = model.num_velocities
        # Entries of the estimator terms' output that hold the stacked Jacobian's kept rows.
        self._jacobian_entries = np.concatenate(
            [nv * nv + nv + 6 * nv * k + nv * r + np.arange(nv) for k, f in enumerate(model.frames) for r in f.rows]
        )
        self._state = np.zeros(model.num_positions + nv)
        self._estimator_out = np.empty(self.estimator_terms_size)
        # Entries of the servo terms' output that hold each frame's R_WO, p_WO and the stacked
        # Jacobian's kept rows (for `frame_kinematics`).
        block = 9 + 3 + 6 * nv + 6
        self._pose_entries = np.concatenate([block * k + np.arange(12) for k in range(len(model.frames))])
        self._servo_jacobian_entries = np.concatenate(
            [block * k + 12 + nv * r + np.arange(nv) for k, f in enumerate(model.frames) for r in f.rows]
        )
        self._terms_state = np.zeros(model.num_positions + nv)
        self._terms_out = np.empty(self.servo_terms_size)
        self._terms_addresses = (self._terms_state.ctypes.data, self._terms_out.ctypes.data)
        self._estimator_addresses = (self._state.ctypes.data, self._estimator_out.ctypes.data)

    @property
    def num_velocities(self) -> int:
        return self.model.num_velocities

    def servo_terms(self, x) -> tuple[list[dict], np.ndarray]:
        """([{"R", "p", "J", "Jdot_v"} per frame], b) for the state x = [q; v]: R_WO, p_WO, the full
        6×nv J_WO and J̇v (rows [ω; v] in world), b = C(q, v) v. For tests and tools: the servo's
        tick calls the compiled law directly."""
        x = np.ascontiguousarray(x, dtype=float)
        out = np.empty(self.servo_terms_size)
        self._servo_terms(x.ctypes.data, out.ctypes.data)
        nv = self.model.num_velocities
        frames, offset = [], 0
        for _ in self.model.frames:
            block = out[offset : offset + 9 + 3 + 6 * nv + 6]
            frames.append(
                {
                    "R": block[:9].reshape(3, 3),
                    "p": block[9:12],
                    "J": block[12 : 12 + 6 * nv].reshape(6, nv),
                    "Jdot_v": block[12 + 6 * nv :],
                }
            )
            offset += block.size
        return frames, out[offset:]

    def frame_kinematics(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J, R_WO, p_WO) at the state x = [q; v], in one compiled call: J the stacked Jacobian of
        the frames' kept rows (as `OperationalFrames.jacobian`), R_WO (frames × 3 × 3) and p_WO
        (frames × 3) every frame's pose (as `OperationalFrames.poses`). New arrays."""
        self._terms_state[:] = x
        self._servo_terms(*self._terms_addresses)
        out = self._terms_out
        poses = out[self._pose_entries].reshape(-1, 12)
        J = out[self._servo_jacobian_entries].reshape(-1, self.model.num_velocities)
        return J, poses[:, :9].reshape(-1, 3, 3), poses[:, 9:]

    def operational_model(self, time: float, q, epsilon: float, row_scale=None):
        """`operational_space_model` at the positions q (with its `row_scale`, None: 1), in one
        compiled call (None when A is not positive definite there: the caller then keeps its own
        evaluation)."""
        from opspace.systems.operational_space import OperationalSpaceModel

        self._state[: self.model.num_positions] = q
        if row_scale is None:
            self._row_scale[:] = 1.0
        else:
            self._row_scale[:] = row_scale
        if not self._estimator_model(
            self._estimator_addresses[0], float(epsilon), self._row_scale_address, self._model_address
        ):
            return None
        out = self._model_out.copy()
        out.flags.writeable = False  # the model is immutable: its arrays are views of this copy
        arrays = {name: out[part].reshape(shape) for name, part, shape in self._model_fields}
        offset = self._model_flags
        return OperationalSpaceModel(
            time=float(time),
            q=np.array(q, dtype=float),
            has_null_space=bool(out[offset]),
            min_singular_value=float(out[offset + 1]),
            bounded=bool(out[offset + 2]),
            **arrays,
        )

    def estimator_terms(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, g, J) at the positions q: J the stacked Jacobian of the frames' kept rows."""
        nq, nv = self.model.num_positions, self.model.num_velocities
        self._state[:nq] = q
        self._estimator_terms(*self._estimator_addresses)
        out = self._estimator_out
        A = out[: nv * nv].reshape(nv, nv).copy()
        g = out[nv * nv : nv * nv + nv].copy()
        J = out[self._jacobian_entries].reshape(-1, nv)
        return A, g, J


def _compile(source: str, destination: pathlib.Path, compiler: list[str], flags: list[str]) -> None:
    destination.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=destination.parent, prefix=".build-") as work:
        source_path = pathlib.Path(work) / "kernel.c"
        source_path.write_text(source)
        output = pathlib.Path(work) / "kernel.so"
        result = subprocess.run(
            [*compiler, *COMPILE_FLAGS, *flags, "-o", str(output), str(source_path), "-lm"],
            capture_output=True,
            text=True,
        )
        if result.returncode != 0:
            raise RuntimeError(f"{compiler[0]} failed: {result.stderr.strip().splitlines()[:3]}")
        os.replace(source_path, destination.with_suffix(".c"))  # kept beside it, for reading
        os.replace(output, destination)  # atomic: readers see the old name or the whole file


def load_kernel(plant, frames, *, setting: str = "servo.compiled") -> CompiledKernel | None:
    """The compiled kernel of `plant` with operational `frames`, or None (logged) where none can be had."""
    try:
        model = TreeModel.from_plant(plant, frames)
    except UnsupportedModel as error:
        LOG.warning("%s: no compiled kernel (%s); Drake's evaluation runs", setting, error)
        return None
    compiler = compiler_command()
    module_flags = python_module_flags()
    abi = sysconfig.get_config_var("SOABI") if module_flags else "no python module"
    key = hashlib.sha256(
        "\n".join([model.fingerprint(), _generator_hash(), *COMPILE_FLAGS, *module_flags, str(abi)]).encode()
    ).hexdigest()[:32]
    module_name = f"opspace_kernel_{key}"
    path = cache_directory() / f"{module_name}.so"
    build = KernelBuild(path=path, cached=path.exists())
    if not build.cached:
        if compiler is None:
            LOG.warning(
                "%s: no C compiler (%r not on the PATH); Drake's evaluation runs",
                setting,
                os.environ.get("CC", "cc"),
            )
            return None
        start = time.perf_counter()
        try:
            dynamics = symbolic_kinematics.derive_dynamics(model)
        except (ValueError, ArithmeticError) as error:  # e.g. a non-finite inertia of the model
            LOG.warning("%s: no compiled kernel (%s); Drake's evaluation runs", setting, error)
            return None
        build.derivation_seconds = time.perf_counter() - start
        start = time.perf_counter()
        source = kernel_codegen.kernel_source(dynamics, module_name)
        build.emission_seconds = time.perf_counter() - start
        build.servo_operations = dynamics.count("servo").total
        build.estimator_operations = dynamics.count("estimator").total
        start = time.perf_counter()
        try:
            _compile(source, path, compiler, module_flags)
        except (OSError, RuntimeError) as error:
            LOG.warning("%s: compiling the kernel failed (%s); Drake's evaluation runs", setting, error)
            return None
        build.compilation_seconds = time.perf_counter() - start
        LOG.info(
            "%s: compiled kernel %s (derivation %.2f s, emission %.2f s, compilation %.2f s)",
            setting,
            path,
            build.derivation_seconds,
            build.emission_seconds,
            build.compilation_seconds,
        )
    try:
        library = ctypes.CDLL(str(path))
    except OSError as error:
        LOG.warning("%s: loading %s failed (%s); Drake's evaluation runs", setting, path, error)
        return None
    module = None
    if module_flags:
        loader = importlib.machinery.ExtensionFileLoader(module_name, str(path))
        spec = importlib.util.spec_from_file_location(module_name, str(path), loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    return CompiledKernel(model, library, build, module)


class CompiledServoLaw:
    """The servo's tick in compiled code: one kernel call with the gains of one servo.

    The estimator's model is packed once per model (its arrays are immutable between estimator
    updates). With the kernel's CPython extension module the arrays are passed as they are (the
    buffer protocol) and Γ, F, the status, the null-space force, ∫e and an augmented object's
    effector dynamics are written straight into the buffers given (the servo's discrete state);
    through ctypes the inputs are copied into one buffer whose address the kernel keeps.

    Args:
        kernel: the model's CompiledKernel.
        parameters: name -> array, every entry of `kernel_codegen.parameter_layout(m, n)`, or of
            `augmented_parameter_layout(m, n)` (m the object's directions) when `augmented`.
        num_task_frames: frames with references (the desired-motion and wrench ports' blocks).
        augmented: the augmented object's law (`opspace_augmented_tick`): one task frame, the
            object's, and every operational frame with its directions.
    """

    def __init__(self, kernel: CompiledKernel, parameters: dict, *, num_task_frames: int, augmented: bool = False):
        model = kernel.model
        n, m_stacked = model.num_velocities, model.num_directions
        self.kernel = kernel
        self.augmented = bool(augmented)
        nx = model.num_positions + n
        k = num_task_frames
        if self.augmented:
            rows = [tuple(f.rows) for f in model.frames]
            if k != 1 or any(r != rows[0] for r in rows):
                raise ValueError("an augmented object's kernel needs one task frame and frames of equal directions")
            m = len(rows[0])
            layout = kernel_codegen.augmented_parameter_layout(m, n)
        else:
            if k != len(model.frames):
                raise ValueError(f"the kernel has {len(model.frames)} operational frames, the servo {k}")
            m = m_stacked
            layout = kernel_codegen.parameter_layout(m, n)
        self._n, self._m = n, m
        blocks = []
        for name, size in layout:
            value = np.asarray(parameters[name], dtype=float).ravel()
            if value.size != size:
                raise ValueError(f"kernel parameter {name} has {value.size} values, expected {size}")
            blocks.append(value)
        self._parameters = np.ascontiguousarray(np.concatenate(blocks))
        sizes = [nx, 24 * k, 6 * k, 6 * k]
        starts = np.cumsum([0] + sizes)
        self._inputs = np.zeros(int(starts[-1]))
        self._slices = [slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]
        self._model_size = sum(size for _, size in kernel_codegen.model_layout(m_stacked, n))
        self._model_buffer = np.zeros(self._model_size)
        # Γ, F, status, null-space force, ∫e, effector dynamics.
        sizes = [n, m, 1, n, m, m_stacked]
        starts = np.cumsum([0] + sizes)
        self._outputs = np.zeros(int(starts[-1]))
        parts = [self._outputs[int(a) : int(b)] for a, b in zip(starts[:-1], starts[1:])]
        self.Gamma, self.F, self._status, self.null_space_force, self.integral, self.effector_dynamics = parts
        self._model = None
        base = self._inputs.ctypes.data
        itemsize = self._inputs.itemsize
        self._addresses = (
            self._parameters.ctypes.data,
            *(base + itemsize * s.start for s in self._slices),
            self._model_buffer.ctypes.data,
            *(part.ctypes.data for part in parts),
        )
        if self.augmented:
            self._function = kernel.augmented_tick_function
            self._module_tick = None if kernel.module is None else kernel.module.augmented_tick
        else:
            self._function = kernel.tick_function
            self._module_tick = None if kernel.module is None else kernel.module.tick
        # Where the servo has no such state (no integral action, not an object): scratch.
        self.scratch_integral = np.zeros(m)
        self.scratch_dynamics = np.zeros(m_stacked)

    def _pack(self, model) -> None:
        self._model_buffer[:] = np.concatenate(
            [
                model.Lambda.ravel(),
                model.Jbar.ravel(),
                model.p,
                model.N_T_g,
                model.N_T_A.ravel(),
                model.N_T.ravel(),
                model.J.ravel(),
                model.A_inv.ravel(),
                [1.0 if model.has_null_space else 0.0, 1.0 if model.bounded else 0.0],
            ]
        )
        self._model = model

    def tick(self, x, model, desired_motion, desired_wrench, measured_wrench, outputs=None) -> int:
        """Γ, F, the status, the null-space force N_T (g − k_vn A v), ∫e (read and advanced in
        place) and an augmented object's effector dynamics for these inputs, into `outputs` = (Γ, F,
        status, null-space force[, ∫e or None[, effector dynamics or None]]) float64 arrays (the
        servo's discrete state) or else into `self.Gamma`, `self.F`, `self.null_space_force`,
        `self.integral`, `self.effector_dynamics`; returns the status bits. With bit 1 (a
        non-finite input) set, nothing but the status is written: the rest keep their values."""
        if model is not self._model:
            self._pack(model)
        if outputs is None:
            outputs = (self.Gamma, self.F, self._status, self.null_space_force, self.integral, self.effector_dynamics)
        else:
            outputs = tuple(outputs) + (None,) * (6 - len(outputs))
            integral = self.scratch_integral if outputs[4] is None else outputs[4]
            dynamics = self.scratch_dynamics if outputs[5] is None else outputs[5]
            outputs = (*outputs[:4], integral, dynamics)
        if self._module_tick is not None:
            inputs = (x, desired_motion, desired_wrench, measured_wrench)
            return self._module_tick(self._parameters, *inputs, self._model_buffer, *outputs)
        status = self._ctypes_tick(x, desired_motion, desired_wrench, measured_wrench, outputs[4])
        if outputs[0] is not self.Gamma:
            if not status & 2:
                outputs[0][:] = self.Gamma
                outputs[1][:] = self.F
                outputs[3][:] = self.null_space_force
                outputs[4][:] = self.integral
                outputs[5][:] = self.effector_dynamics
            outputs[2][0] = status
        return status

    def tick_into(self, x, model, desired_motion, desired_wrench, measured_wrench, Gamma, F, status, N, integral, a):
        """`tick` with every output given (Γ, F, status, null-space force, ∫e, effector
        dynamics: the servo's discrete state, or `scratch_integral` / `scratch_dynamics` where
        the servo has none): the servo's path at every tick. Returns the status bits."""
        if model is not self._model:
            self._pack(model)
        if self._module_tick is not None:
            return self._module_tick(
                self._parameters, x, desired_motion, desired_wrench, measured_wrench, self._model_buffer,
                Gamma, F, status, N, integral, a,
            )  # fmt: skip
        return self.tick(
            x, model, desired_motion, desired_wrench, measured_wrench, outputs=(Gamma, F, status, N, integral, a)
        )

    def _ctypes_tick(self, x, desired_motion, desired_wrench, measured_wrench, integral=None) -> int:
        inputs, (sx, sm, sd, ss) = self._inputs, self._slices
        inputs[sx] = x
        inputs[sm] = desired_motion
        inputs[sd] = desired_wrench
        inputs[ss] = measured_wrench
        if integral is not None and integral is not self.integral:
            self.integral[:] = integral
        return self._function(*self._addresses)


# ---- the active-set solve of the allocator's QP (systems.force_allocation.active_set_solution) ----

ACTIVE_SET_SOURCE = r"""
#include <math.h>
/* systems.force_allocation.active_set_solution, line by line: the QP min ½ xᵀPx + qᵀx s.t.
   l ≤ Ax ≤ u (P n×n, A rows×n, row-major) on the active set that the multipliers y name; returns 1
   with x and the multipliers written when the result is optimal (primal feasible to
   eps_abs + eps_rel · size, every multiplier of the right sign), else 0. work: (n + rows)² +
   2 (n + rows) doubles; flags: 2 rows ints. The KKT system is solved by LU with partial pivoting
   (LAPACK's dgesv, which numpy.linalg.solve calls, does the same), rejected when a pivot is 0. */
int opspace_active_set_solution(int n, int rows, const double* P, const double* q, const double* A,
                                const double* l, const double* u, const double* y, double eps_abs, double eps_rel,
                                double* x, double* multipliers, double* work, int* flags) {
  double size = 0.0;
  for (int i = 0; i < rows; ++i) {
    if (!isfinite(y[i])) return 0;
    size = fabs(y[i]) > size ? fabs(y[i]) : size;
  }
  int* upper = flags;
  int* lower = flags + rows;
  int active = 0;
  for (int i = 0; i < rows; ++i) {
    const int equality = l[i] == u[i];
    upper[i] = equality || y[i] > 1e-6 * size;
    lower[i] = !upper[i] && y[i] < -1e-6 * size;
    active += upper[i] || lower[i];
  }
  if (active > n) return 0;
  const int k = n + active;
  double* K = work;
  double* z = work + k * k;
  double* Ax = z + k;
  for (int i = 0; i < k * k; ++i) K[i] = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) K[i * k + j] = P[i * n + j];
  int r = n;
  double b_size = 0.0;
  for (int i = 0; i < rows; ++i) {
    if (!(upper[i] || lower[i])) continue;
    const double b = upper[i] ? u[i] : l[i];
    if (!isfinite(b)) return 0;
    b_size = fabs(b) > b_size ? fabs(b) : b_size;
    for (int j = 0; j < n; ++j) K[r * k + j] = K[j * k + r] = A[i * n + j];
    z[r] = b;
    ++r;
  }
  for (int i = 0; i < n; ++i) z[i] = -q[i];
  /* LU with partial pivoting, applied to z as it goes */
  for (int c = 0; c < k; ++c) {
    int pivot = c;
    for (int i = c + 1; i < k; ++i)
      if (fabs(K[i * k + c]) > fabs(K[pivot * k + c])) pivot = i;
    if (K[pivot * k + c] == 0.0) return 0;
    if (pivot != c) {
      for (int j = 0; j < k; ++j) {
        const double t = K[c * k + j];
        K[c * k + j] = K[pivot * k + j];
        K[pivot * k + j] = t;
      }
      const double t = z[c];
      z[c] = z[pivot];
      z[pivot] = t;
    }
    for (int i = c + 1; i < k; ++i) {
      const double factor = K[i * k + c] / K[c * k + c];
      if (factor == 0.0) continue;
      for (int j = c + 1; j < k; ++j) K[i * k + j] -= factor * K[c * k + j];
      z[i] -= factor * z[c];
    }
  }
  for (int i = k - 1; i >= 0; --i) {
    double s = z[i];
    for (int j = i + 1; j < k; ++j) s -= K[i * k + j] * z[j];
    z[i] = s / K[i * k + i];
  }
  for (int i = 0; i < k; ++i)
    if (!isfinite(z[i])) return 0;
  double Ax_size = 0.0, multiplier_size = 0.0;
  r = n;
  for (int i = 0; i < rows; ++i) {
    double s = 0.0;
    for (int j = 0; j < n; ++j) s += A[i * n + j] * z[j];
    Ax[i] = s;
    Ax_size = fabs(s) > Ax_size ? fabs(s) : Ax_size;
    multipliers[i] = (upper[i] || lower[i]) ? z[r++] : 0.0;
    multiplier_size = fabs(multipliers[i]) > multiplier_size ? fabs(multipliers[i]) : multiplier_size;
  }
  const double tolerance = eps_abs + eps_rel * (Ax_size > b_size ? Ax_size : b_size);
  for (int i = 0; i < rows; ++i)
    if (Ax[i] > u[i] + tolerance || Ax[i] < l[i] - tolerance) return 0;
  const double sign_tolerance = 1e-9 * (multiplier_size > 1e-300 ? multiplier_size : 1e-300);
  for (int i = 0; i < rows; ++i) {
    if (upper[i] && l[i] != u[i] && multipliers[i] < -sign_tolerance) return 0;
    if (lower[i] && multipliers[i] > sign_tolerance) return 0;
  }
  for (int i = 0; i < n; ++i) x[i] = z[i];
  return 1;
}

/* The allocator's hard level on last tick's active set, from its data (MinimumEffortQP.solve's
   active-set path, fused): the scaled objective P̃ = D P D / c of P = 2 J W Jᵀ (c = max diag P,
   D = √c diag(P)^(-1/2)) within the pattern `mask`, Ã = [G; J_torqueᵀ; E] D, q̃ = D J (2 W Γ_N) / c,
   the warm multipliers / c; then opspace_active_set_solution; F = D x̃ and y = c ỹ. Returns 1
   with F (mN) and y (rows) written when accepted. Scratch: P (mN²), A (rows·mN), q, D (mN),
   y0 (rows), x (mN), multipliers (rows), work and flags as opspace_active_set_solution's. */
int opspace_allocator_exact(int mN, int n, int m, int nt, int k, const double* J, const double* w2,
                            const double* mask, const double* G, const int* torque_rows, const double* E,
                            const double* Gamma_N, const double* l, const double* u, const double* y_warm,
                            double eps_abs, double eps_rel, double* P, double* A, double* q, double* D,
                            double* y0, double* x, double* multipliers, double* work, int* flags, double* F,
                            double* y) {
  const int rows = m + nt + k;
  for (int i = 0; i < mN; ++i)
    for (int j = 0; j < mN; ++j) {
      double s = 0.0;
      for (int t = 0; t < n; ++t) s += J[i * n + t] * w2[t] * J[j * n + t];
      P[i * mN + j] = s;
    }
  double c = P[0];
  for (int i = 1; i < mN; ++i)
    if (P[i * mN + i] > c) c = P[i * mN + i];
  if (!(c > 0.0 && isfinite(c))) c = 1.0;
  const double root_c = sqrt(c);
  for (int i = 0; i < mN; ++i) {
    const double d = P[i * mN + i];
    D[i] = 1.0 / sqrt(d > 1e-12 * c ? d : 1e-12 * c); /* s_i; D = √c s below */
  }
  for (int i = 0; i < mN; ++i)
    for (int j = 0; j < mN; ++j) P[i * mN + j] = P[i * mN + j] * (D[i] * D[j]) * mask[i * mN + j];
  for (int i = 0; i < mN; ++i) D[i] *= root_c;
  for (int r = 0; r < m; ++r)
    for (int j = 0; j < mN; ++j) A[r * mN + j] = G[r * mN + j] * D[j];
  for (int t = 0; t < nt; ++t)
    for (int j = 0; j < mN; ++j) A[(m + t) * mN + j] = J[j * n + torque_rows[t]] * D[j];
  for (int r = 0; r < k; ++r)
    for (int j = 0; j < mN; ++j) A[(m + nt + r) * mN + j] = E[r * mN + j] * D[j];
  for (int i = 0; i < mN; ++i) {
    double s = 0.0;
    for (int t = 0; t < n; ++t) s += J[i * n + t] * (w2[t] * Gamma_N[t]);
    q[i] = D[i] * s / c;
  }
  for (int i = 0; i < rows; ++i) y0[i] = y_warm[i] / c;
  if (!opspace_active_set_solution(mN, rows, P, q, A, l, u, y0, eps_abs, eps_rel, x, multipliers, work, flags))
    return 0;
  for (int i = 0; i < mN; ++i) {
    F[i] = D[i] * x[i];
    if (!isfinite(F[i])) return 0;
  }
  for (int i = 0; i < rows; ++i) {
    y[i] = c * multipliers[i];
    if (!isfinite(y[i])) return 0;
  }
  return 1;
}
"""


class CompiledActiveSetSolver:
    """`opspace_active_set_solution` (ACTIVE_SET_SOURCE) over numpy arrays: `solve(P, q, A, l, u,
    y, eps_abs=, eps_rel=)` has the signature and results of `force_allocation.active_set_solution`."""

    def __init__(self, library: ctypes.CDLL):
        function = library.opspace_active_set_solution
        pointer = ctypes.c_void_p
        function.argtypes = [
            ctypes.c_int,
            ctypes.c_int,
            *[pointer] * 6,
            ctypes.c_double,
            ctypes.c_double,
            *[pointer] * 4,
        ]
        function.restype = ctypes.c_int
        self._function = function
        self._buffers = {}
        exact = library.opspace_allocator_exact
        exact.argtypes = [*[ctypes.c_int] * 5, *[pointer] * 10, ctypes.c_double, ctypes.c_double, *[pointer] * 11]
        exact.restype = ctypes.c_int
        self._exact = exact

    def exact_allocation(self, **constants) -> CompiledExactAllocation:
        """The fused hard-level active-set path for a MinimumEffortQP with these constants (n, m,
        N, k, two_weights, mask, G, torque_rows, eps_abs, eps_rel)."""
        return CompiledExactAllocation(self._exact, **constants)

    def solve(self, P, q, A, l, u, y, *, eps_abs: float, eps_rel: float):
        if y is None:
            return None
        n, rows = P.shape[0], A.shape[0]
        buffers = self._buffers.get((n, rows))
        if buffers is None:
            buffers = self._buffers[(n, rows)] = _ActiveSetBuffers(n, rows)
        # Copied into buffers whose addresses were taken once: numpy's `.ctypes.data` costs more
        # than the copy of these small arrays.
        for destination, source in zip(buffers.inputs, (P, q, A, l, u, y)):
            np.copyto(destination, source)
        accepted = self._function(
            n, rows, *buffers.input_addresses, float(eps_abs), float(eps_rel), *buffers.output_addresses
        )
        return (buffers.x.copy(), buffers.multipliers.copy()) if accepted else None


class CompiledExactAllocation:
    """`opspace_allocator_exact` bound to one MinimumEffortQP's constants: `(J, E, Γ_N, l, u,
    y_warm) -> (F, y)` or None, the result of its hard level's active-set path (to round-off)."""

    def __init__(self, function, *, n, m, N, k, two_weights, mask, G, torque_rows, eps_abs, eps_rel):
        mN = m * N
        nt = len(torque_rows)
        rows = m + nt + k
        size = mN + rows
        self._function = function
        # Every array the C function reads or writes, in its argument order, held here so their
        # addresses stay valid: the constants (copies), the per-tick inputs (copied in by
        # __call__), the scratch (P, A, q, D, y0, x, multipliers, work, flags) and the outputs.
        self._J, self._E = np.zeros((mN, n)), np.zeros((max(k, 1), mN))
        self._Gamma_N, self._l, self._u, self._y_warm = np.zeros(n), np.zeros(rows), np.zeros(rows), np.zeros(rows)
        self._F, self._y = np.zeros(mN), np.zeros(rows)
        inputs = [
            self._J, np.array(two_weights, dtype=float), np.array(mask, dtype=float), np.array(G, dtype=float),
            np.array(torque_rows, dtype=np.intc), self._E, self._Gamma_N, self._l, self._u, self._y_warm,
        ]  # fmt: skip
        scratch = [np.zeros(a) for a in (mN * mN, rows * mN, mN, mN, rows, mN, rows, size * size + 2 * size)]
        scratch.append(np.zeros(2 * rows, dtype=np.intc))
        self._arrays = inputs + scratch + [self._F, self._y]
        self._arguments = (
            mN, n, m, nt, k,
            *(a.ctypes.data for a in inputs), float(eps_abs), float(eps_rel),
            *(a.ctypes.data for a in scratch), self._F.ctypes.data, self._y.ctypes.data,
        )  # fmt: skip
        self._has_internal = k > 0

    def __call__(self, J, E, Gamma_N, l, u, y_warm):
        np.copyto(self._J, J)
        if self._has_internal:
            np.copyto(self._E, E)
        np.copyto(self._Gamma_N, Gamma_N)
        np.copyto(self._l, l)
        np.copyto(self._u, u)
        np.copyto(self._y_warm, y_warm)
        if not self._function(*self._arguments):
            return None
        return self._F.copy(), self._y.copy()


class _ActiveSetBuffers:
    """The active-set solve's arrays for one problem size, and their addresses."""

    def __init__(self, n: int, rows: int):
        size = n + rows
        self.inputs = (
            np.empty((n, n)),
            np.empty(n),
            np.empty((rows, n)),
            np.empty(rows),
            np.empty(rows),
            np.empty(rows),
        )
        self.x, self.multipliers = np.empty(n), np.empty(rows)
        self.work, self.flags = np.empty(size * size + 2 * size), np.empty(2 * rows, dtype=np.intc)
        self.input_addresses = tuple(a.ctypes.data for a in self.inputs)
        self.output_addresses = tuple(a.ctypes.data for a in (self.x, self.multipliers, self.work, self.flags))


@functools.cache
def load_active_set_solver() -> CompiledActiveSetSolver | None:
    """The compiled active-set solve (cached like the kernels, by its source's hash), or None
    (logged) without a C compiler: `force_allocation.active_set_solution` then runs in numpy."""
    key = hashlib.sha256("\n".join([ACTIVE_SET_SOURCE, *COMPILE_FLAGS]).encode()).hexdigest()[:32]
    path = cache_directory() / f"opspace_active_set_{key}.so"
    if not path.exists():
        compiler = compiler_command()
        if compiler is None:
            LOG.warning("allocator.compiled: no C compiler; the active-set solve runs in numpy")
            return None
        try:
            _compile(ACTIVE_SET_SOURCE, path, compiler, [])
        except (OSError, RuntimeError) as error:
            LOG.warning("allocator.compiled: compiling the active-set solve failed (%s); numpy runs", error)
            return None
    try:
        return CompiledActiveSetSolver(ctypes.CDLL(str(path)))
    except OSError as error:
        LOG.warning("allocator.compiled: loading %s failed (%s); numpy runs", path, error)
        return None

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
        self.tick_function.argtypes = [pointer] * 10
        self.tick_function.restype = ctypes.c_int
        self.servo_terms_size = kernel_codegen.servo_terms_size(model)
        self.estimator_terms_size = kernel_codegen.estimator_terms_size(model)
        nv = model.num_velocities
        # Entries of the estimator terms' output that hold the stacked Jacobian's kept rows.
        self._jacobian_entries = np.concatenate(
            [nv * nv + nv + 6 * nv * k + nv * r + np.arange(nv) for k, f in enumerate(model.frames) for r in f.rows]
        )
        self._state = np.zeros(model.num_positions + nv)
        self._estimator_out = np.empty(self.estimator_terms_size)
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

    The inputs are copied into one buffer whose address the kernel keeps (numpy's per-array
    pointer lookup costs more than the copies), the estimator's model is packed once per model
    (its arrays are immutable between estimator updates), and Γ, F and the status come back in one
    output buffer.

    Args:
        kernel: the model's CompiledKernel.
        parameters: name -> array, every entry of `kernel_codegen.parameter_layout(m, n)`.
        num_task_frames: frames with references (the desired-motion and wrench ports' blocks).
    """

    def __init__(self, kernel: CompiledKernel, parameters: dict, *, num_task_frames: int):
        model = kernel.model
        n, m = model.num_velocities, model.num_directions
        self.kernel = kernel
        self._n, self._m = n, m
        nx = model.num_positions + n
        k = num_task_frames
        if k != len(model.frames):
            raise ValueError(f"the kernel has {len(model.frames)} operational frames, the servo {k}")
        blocks = []
        for name, size in kernel_codegen.parameter_layout(m, n):
            value = np.asarray(parameters[name], dtype=float).ravel()
            if value.size != size:
                raise ValueError(f"kernel parameter {name} has {value.size} values, expected {size}")
            blocks.append(value)
        self._parameters = np.ascontiguousarray(np.concatenate(blocks))
        sizes = [nx, 24 * k, 6 * k, 6 * k]
        starts = np.cumsum([0] + sizes)
        self._inputs = np.zeros(int(starts[-1]))
        self._slices = [slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]
        self._model_size = sum(size for _, size in kernel_codegen.model_layout(m, n))
        self._model_buffer = np.zeros(self._model_size)
        self._outputs = np.zeros(n + m + 1 + n)
        self._model = None
        base = self._inputs.ctypes.data
        itemsize = self._inputs.itemsize
        out = self._outputs.ctypes.data
        self._addresses = (
            self._parameters.ctypes.data,
            *(base + itemsize * s.start for s in self._slices),
            self._model_buffer.ctypes.data,
            out,
            out + itemsize * n,
            out + itemsize * (n + m),
            out + itemsize * (n + m + 1),
        )
        self._function = kernel.tick_function
        self._module_tick = None if kernel.module is None else kernel.module.tick
        self.Gamma = self._outputs[:n]
        self.F = self._outputs[n : n + m]
        self._status = self._outputs[n + m : n + m + 1]
        self.null_space_force = self._outputs[n + m + 1 :]

    def _pack(self, model) -> None:
        self._model_buffer[:] = np.concatenate(
            [
                model.Lambda.ravel(),
                model.Jbar.ravel(),
                model.p,
                model.N_T_g,
                model.N_T_A.ravel(),
                model.N_T.ravel(),
                [1.0 if model.has_null_space else 0.0, 1.0 if model.bounded else 0.0],
            ]
        )
        self._model = model

    def tick(self, x, model, desired_motion, desired_wrench, measured_wrench, outputs=None) -> int:
        """Γ, F, the status and the null-space force N_T (g − k_vn A v) for these inputs, into
        `outputs` = (Γ, F, status, null-space force) float64 arrays (the servo's discrete state) or
        else into `self.Gamma`, `self.F`, `self.null_space_force`; returns the status bits. With
        bit 1 (a non-finite input) set, Γ, F and the null-space force are not written: they keep
        their values."""
        if model is not self._model:
            self._pack(model)
        if self._module_tick is not None:
            if outputs is None:
                outputs = (self.Gamma, self.F, self._status, self.null_space_force)
            inputs = (x, desired_motion, desired_wrench, measured_wrench)
            return self._module_tick(self._parameters, *inputs, self._model_buffer, *outputs)
        status = self._ctypes_tick(x, desired_motion, desired_wrench, measured_wrench)
        if outputs is not None:
            if not status & 2:
                outputs[0][:] = self.Gamma
                outputs[1][:] = self.F
                outputs[3][:] = self.null_space_force
            outputs[2][0] = status
        return status

    def _ctypes_tick(self, x, desired_motion, desired_wrench, measured_wrench) -> int:
        inputs, (sx, sm, sd, ss) = self._inputs, self._slices
        inputs[sx] = x
        inputs[sm] = desired_motion
        inputs[sd] = desired_wrench
        inputs[ss] = measured_wrench
        return self._function(*self._addresses)

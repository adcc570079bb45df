"""A LeafSystem base for Python systems that sit next to a discrete MultibodyPlant.

pydrake 1.51's trampoline for `System.DoGetWitnessFunctions` asks pybind11 for a Python
override at every call. When the class has none, that lookup raises and clears an
AttributeError, about 25 µs per system here. The Simulator asks every subsystem again after each
unrestricted update, and a discrete MultibodyPlant has one at every step (its sampled output
ports live in abstract state). So each Python LeafSystem in such a diagram paid ~25 µs per plant
step before doing any work: more than the servo's whole tick.

The remedy is to name a C++ function as the attribute. pybind11 treats a C++ function as "not
overridden": it keeps Drake's own C++ `DoGetWitnessFunctions` (the witness functions the system
declared, if any) and caches that answer per class, so later calls never reach Python.
`benchmarks/bench_single_arm.py` measures the gain (see benchmarks/README.md).
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem


class LeafSystemWithoutWitnesses(LeafSystem):
    """A `LeafSystem` whose witness functions are Drake's C++ answer, asked without Python.

    Derive from it instead of `LeafSystem` for a Python system of your own: it behaves the same
    (witness functions declared with `DeclareWitnessFunction` are still found), and a Simulator
    step of a diagram with a discrete MultibodyPlant no longer pays ~25 µs for it.
    """

    # pybind11 C++ functions: its override lookup takes them for "not overridden" and caches
    # that per class. (DoCalcTimeDerivatives is asked the same way whenever the diagram has
    # continuous state, as a continuous MultibodyPlant has; these systems have none.)
    DoGetWitnessFunctions = LeafSystem.GetWitnessFunctions
    DoCalcTimeDerivatives = LeafSystem.CalcTimeDerivatives

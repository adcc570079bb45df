"""LeafSystemWithoutWitnesses: Drake's witness semantics kept, pydrake's per-step lookup gone."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import LeafSystem, PublishEvent, WitnessFunctionDirection

import opspace
from opspace.systems.leaf_system import LeafSystemWithoutWitnesses


class _Falling(LeafSystemWithoutWitnesses):
    """x' = -1 from x = 1, with a witness on x that records when it crossed zero."""

    def __init__(self):
        super().__init__()
        self.DeclareContinuousState(1)
        self.crossed_at = []
        self._witness = self.MakeWitnessFunction(
            "x_crosses_zero",
            WitnessFunctionDirection.kPositiveThenNonPositive,
            lambda context: context.get_continuous_state_vector()[0],
            PublishEvent(self._record),
        )

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetAtIndex(0, -1.0)

    def DoGetWitnessFunctions(self, context):
        return [self._witness]

    def _record(self, context, event):
        self.crossed_at.append(context.get_time())


class _Declared(LeafSystemWithoutWitnesses):
    def __init__(self):
        super().__init__()
        self.DeclarePeriodicPublishEvent(0.01, 0.0, lambda context: None)


def test_a_subclass_may_still_override_the_witness_functions_and_derivatives():
    """A subclass's own Python overrides win, as with LeafSystem: the witness fires at x = 0."""
    system = _Falling()
    context = system.CreateDefaultContext()
    context.SetContinuousState([1.0])
    context.SetAccuracy(1e-6)  # the witness's isolation tolerance
    simulator = Simulator(system, context)
    simulator.AdvanceTo(2.0)
    assert len(system.crossed_at) == 1
    # The closed form crossing is t = 1; the witness isolates it to the context's accuracy.
    assert abs(system.crossed_at[0] - 1.0) < 1e-5
    np.testing.assert_allclose(simulator.get_context().get_continuous_state_vector()[0], -1.0, atol=1e-12)


def test_without_overrides_the_answer_is_drakes_own():
    """No witness functions, no derivatives: the C++ defaults, asked through a C++ function."""
    system = _Declared()
    context = system.CreateDefaultContext()
    assert system.GetWitnessFunctions(context) == []
    assert system.DoGetWitnessFunctions is not None and not inspect.isfunction(
        inspect.getattr_static(LeafSystemWithoutWitnesses, "DoGetWitnessFunctions")
    )
    simulator = Simulator(system, context)
    simulator.AdvanceTo(0.1)


def test_every_python_leaf_system_of_opspace_derives_from_it():
    """Each costs ~25 µs per plant step otherwise (see systems/leaf_system.py)."""
    offenders = []
    for info in pkgutil.walk_packages(opspace.__path__, "opspace."):
        if info.name.startswith(("opspace.tests", "opspace.benchmarks", "opspace.examples")):
            continue
        module = importlib.import_module(info.name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ != module.__name__ or not issubclass(cls, LeafSystem):
                continue
            if not issubclass(cls, LeafSystemWithoutWitnesses):
                offenders.append(f"{cls.__module__}.{cls.__qualname__}")
    assert offenders == []

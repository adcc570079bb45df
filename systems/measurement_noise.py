"""MeasurementNoise: a sensor's seeded Gaussian noise and quantisation, sample by sample."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector

from opspace.systems.leaf_system import LeafSystemWithoutWitnesses


class MeasurementNoise(LeafSystemWithoutWitnesses):
    """What a sensor reports of a signal: y = Q(u + σ ⊙ w), w ~ N(0, I), held per sample.

    .. pydrake_system::

        name: MeasurementNoise
        input_ports:
        - true_value
        output_ports:
        - measured_value

    The noise w of sample k (the k-th period, k = round(t / period)) is drawn from a generator
    seeded by (seed, stream, k): it depends on the seed and the sample alone, never on how often or in
    which order the output is evaluated, so a run is reproducible and every reader of one tick
    sees the same measurement. Q rounds entry i to a multiple of `resolution[i]` (an encoder's
    count) where that is positive. The output has direct feedthrough: a noisy sensor adds no delay.

    Args:
        size: the signal's size.
        standard_deviation: σ, one per entry (or one for all), in the signal's units.
        resolution: the quantisation step, one per entry (or one for all); 0: none.
        period: the sampling period the noise is held over, s (the servo's).
        seed: the generator's seed.
        stream: tells apart several sensors that share a seed (their draws are independent).
    """

    def __init__(self, *, size: int, standard_deviation, resolution=0.0, period: float, seed: int = 0, stream: int = 0):
        super().__init__()
        sigma = np.broadcast_to(np.asarray(standard_deviation, dtype=float), (size,)).copy()
        step = np.broadcast_to(np.asarray(resolution, dtype=float), (size,)).copy()
        if not (np.all(np.isfinite(sigma)) and np.all(sigma >= 0)):
            raise ValueError(f"standard_deviation={standard_deviation!r} must be finite and non-negative")
        if not (np.all(np.isfinite(step)) and np.all(step >= 0)):
            raise ValueError(f"resolution={resolution!r} must be finite and non-negative")
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period={period!r} must be positive")
        self._sigma, self._step, self._period = sigma, step, float(period)
        self._seed, self._stream = int(seed), int(stream)
        self._noisy = bool(np.any(sigma > 0))
        self._quantised = np.flatnonzero(step > 0)
        self._input = self.DeclareVectorInputPort(name="true_value", size=size)
        self.DeclareVectorOutputPort("measured_value", size, self._calc)

    def get_true_value_input_port(self):
        return self._input

    def get_measured_value_output_port(self):
        return self.get_output_port(0)

    def noise(self, time: float) -> np.ndarray:
        """σ ⊙ w of the sample that holds at `time`."""
        if not self._noisy:
            return np.zeros_like(self._sigma)
        sample = int(round(time / self._period))
        return self._sigma * np.random.default_rng([self._seed, self._stream, sample]).standard_normal(self._sigma.size)

    def Measure(self, value: np.ndarray, time: float) -> np.ndarray:
        """y = Q(u + σ ⊙ w) for the true value u at `time` (pure in its arguments)."""
        y = np.asarray(value, dtype=float) + self.noise(time)
        if len(self._quantised):
            steps = self._step[self._quantised]
            y[self._quantised] = np.round(y[self._quantised] / steps) * steps
        return y

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(self.Measure(self._input.Eval(context), context.get_time()))

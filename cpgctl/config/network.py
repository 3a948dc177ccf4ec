"""The network (Sec. V-A, eq. 1-10) and training configs; frequency adaptation (beyond the paper)."""

from __future__ import annotations

from typing import Literal

from cpgctl.config.base import MAX_DURATION, MAX_SEED, Duration, _Model, between
from pydantic import (
    model_validator,
)


class MatsuokaConfig(_Model):
    """Matsuoka oscillator parameters, eq. (7)-(10)."""

    tau: between(1e-3, 100) = 0.5
    gamma: between(1e-3, 100) = 0.25
    alpha: between(0, 100) = 2.5
    beta: between(0, 100) = 2.5
    lambda1: between(-100, 100) = 0.5
    lambda2: between(0, 100) = 0.05


class EtaConfig(_Model):
    """Learning-rate schedule eta(t) of eq. (1): constant, or eta0 / (1 + t / tau) (decaying)."""

    kind: Literal["constant", "decaying"] = "constant"
    eta0: between(0, 100, above=True) = 1.0
    tau: between(0, MAX_DURATION, above=True) = 100.0


class LayerCouplingConfig(_Model):
    """The input term h(c - lambda1) lambda2 of eq. (10) for one CPG layer; a field left out (None)
    takes the shared ``matsuoka`` value, so the default is the paper's shared set (beyond the paper)."""

    lambda1: between(-100, 100) | None = None
    lambda2: between(0, 100) | None = None


class AdaptationConfig(_Model):
    """Frequency adaptation (beyond the paper; cpgctl.neuro.adaptation, eq. A1-A4): one omega per run shared by
    its 30 CPGs, dy/dt = omega f(y, c). Off by default: the paper's fixed CPGs."""

    enabled: bool = False
    omega0: between(0.1, 10, above=True) | None = None
    """omega at the start of training (an evaluation starts from the trained one); None: the gait's,
    tuned_period / gait.period (the paper's ratio of free to gait period at every period)."""
    tuned_period: between(0.1, 100) = 2.23
    """The gait period the CPG parameters are tuned for (Sec. V-B: 2.23 s; there omega0 = 1)."""
    omega_min: between(0.1, 10, above=True) = 0.5
    omega_max: between(0.1, 10, above=True) = 2.0
    """omega is clipped to [omega_min, omega_max]; the log counts the clipped steps."""
    hebbian_gain: between(0, 100) = 0.0
    """eps_H of the Hebbian term (A2), per unit of input and phase response."""
    detector_gain: between(0, 10) = 0.1
    """K_d of the frequency detector (A4) while the weights learn (drive: the target pulses), 1/s."""
    follow_gain: between(0, 10) = 0.3
    """K_d when the weights are frozen (evaluation; drive: the inputs of ``layers``), 1/s; 0 freezes omega."""
    detector_tau: between(0.05, 1000) = 4.0
    """tau_d (s): low-pass of the detector (A3) and of its rate (A4)."""
    detector_weights: Literal["phasor", "drive"] = "phasor"
    """(A4) weights each CPG's rate by |z_j|^2 (phasor), or by its drive's power (drive: the low-pass then
    does not hide a large error, -20 % is reached in 40 s, but the phase is no longer held at -10 %; docs: guide/frequency-adaptation.md)."""
    dead_band: between(0, 1) = 0.004
    """Hz: a detected frequency error below this moves omega by nothing while the weights learn (CPGs
    entrained to the targets show none: omega stays at its start, tuned_period / T)."""
    follow_dead_band: between(0, 1) = 0.0
    """Hz: the dead band when the weights are frozen."""
    warmup: between(0, MAX_DURATION) = 20.0
    """Seconds after a start (training or evaluation) in which the detector's filters settle and omega stays."""
    layers: Literal["motor", "sensory", "all"] = "sensory"
    """The CPGs whose inputs and phases drive omega (the detector's training pulses are the motor joints')."""

    @model_validator(mode="after")
    def _bounds(self):
        if self.omega_min >= self.omega_max:
            raise ValueError(f"omega_min ({self.omega_min:g}) must be below omega_max ({self.omega_max:g})")
        if self.omega0 is not None and not self.omega_min <= self.omega0 <= self.omega_max:
            raise ValueError(f"omega0 ({self.omega0:g}) must lie in [omega_min, omega_max] = "
                             f"[{self.omega_min:g}, {self.omega_max:g}]")
        return self

    def start(self, period: float) -> float:
        """omega at the start of a training of a gait of ``period`` s."""
        return self.tuned_period / period if self.omega0 is None else self.omega0


class NetworkConfig(_Model):
    matsuoka: MatsuokaConfig = MatsuokaConfig()
    sensory_coupling: LayerCouplingConfig = LayerCouplingConfig()
    """lambda1, lambda2 of the 18 sensory CPGs (input x_i) where they differ from ``matsuoka``."""
    motor_coupling: LayerCouplingConfig = LayerCouplingConfig()
    """lambda1, lambda2 of the 12 motor CPGs (input c_j) where they differ from ``matsuoka``."""
    activation_threshold: between(0, 0.99) = 0.0
    """theta: c_j = sum_i W[i, j] h(a^sens_{i,j} - theta) / (1 - theta) (eq. 2 with the threshold of
    eq. 10 applied to each sensory activation before the sum, rescaled so that a full peak still gives
    1); 0 is the paper's eq. (2). Beyond the paper."""
    eps_sensory: between(0, 1000, above=True) = 12.0
    eps_motor: between(0, 1000, above=True) = 4.0
    dt: between(1e-4, 0.05) = 0.01
    init_state_scale: between(0, 10) = 0.1
    init_weight_scale: between(0, 10) = 0.3
    eta: EtaConfig = EtaConfig()
    adaptation: AdaptationConfig = AdaptationConfig()
    """Frequency adaptation (beyond the paper), off by default."""

    @model_validator(mode="after")
    def _euler_stable(self):
        fastest = min(self.matsuoka.tau, self.matsuoka.gamma)
        if fastest < self.dt:
            raise ValueError(f"matsuoka.tau and matsuoka.gamma must be at least dt ({self.dt:g} s) for the "
                             f"explicit Euler step, got {fastest:g}")
        top = self.adaptation.omega_max if self.adaptation.enabled else 1.0
        if fastest < top * self.dt:
            raise ValueError(f"adaptation.omega_max: omega_max x dt ({top:g} x {self.dt:g} s) must not exceed "
                             f"matsuoka.tau and matsuoka.gamma ({fastest:g} s) for the explicit Euler step")
        return self


class TrainingConfig(_Model):
    duration: Duration = 400.0
    seed: between(0, MAX_SEED, kind=int) = 0
    log_every: between(1, 100_000, kind=int) = 10


# --------------------------------------------------------------------------- gait (protocol §2)

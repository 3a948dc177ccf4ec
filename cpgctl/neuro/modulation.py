"""Phase control modulation, eq. (4)-(6): from motor RBF activations to joint commands.

Joint order coxa(1..6), femur(1..6); angles in degrees (the calibrated reading of the paper's
units, protocol §5): p[t+1] = p[t] + G * nu[t].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgctl.config import ModulationConfig


def per_joint(values) -> np.ndarray:
    """A coxa/femur pair of values as a (12,) array: coxa(1..6), femur(1..6)."""
    return np.repeat([values.coxa, values.femur], 6).astype(float)


def per_leg(value) -> np.ndarray:
    """One value for every leg, or {leg: value} (legs left out: 0), as a (6,) array of legs 1..6."""
    if isinstance(value, dict):
        return np.array([float(value.get(k, 0.0)) for k in range(1, 7)])
    return np.full(6, float(value))


def sweep_scale(coxa_sweep: dict[int, float]) -> np.ndarray:
    """(12,) factors of sigma_e, sigma_f: ``ModulationConfig.coxa_sweep`` on the coxa entries of its legs, 1 elsewhere
    (all 1, the paper's eq. 4, for {}; a factor 1 leaves sigma bit for bit)."""
    scale = np.ones(12)
    for leg, s in coxa_sweep.items():
        scale[leg - 1] = s
    return scale


def rest_pose(cfg: ModulationConfig) -> np.ndarray:
    """(12,) p_rest of eq. (6): ``cfg.p_rest`` per joint, the coxa of a leg in ``cfg.coxa_rest`` at its own angle."""
    rest = per_joint(cfg.p_rest)
    for leg, angle in cfg.coxa_rest.items():
        rest[leg - 1] = angle
    return rest


@dataclass(frozen=True)
class Modulation:
    """Calibrated constants of eq. (4)-(6), each (12,) except theta1, theta2 (floats; theta2 is (12,) with
    ``ModulationConfig.theta2_coxa``); stacked for a batch (``stack``) each gains a leading batch axis."""

    sigma_e: np.ndarray
    sigma_f: np.ndarray
    gain: np.ndarray
    p_rest: np.ndarray
    theta1: float
    theta2: float
    kappa: np.ndarray | None = None
    """(12,) peak threshold of each joint's activations (beyond the paper, ``ModulationConfig.kappa``); all 0
    (the paper's eq. 4) skips it."""

    search: np.ndarray | None = None
    """(12,) least femur descend command of an airborne foot, femur entries only (beyond the paper,
    ``ModulationConfig.search``); all 0 (the paper's eq. 5) skips it."""

    stance: np.ndarray | None = None
    """(12,) least coxa extensor activation of a foot on the ground, coxa entries only (beyond the paper,
    ``ModulationConfig.stance_retract``); all 0 (the paper's eq. 4) skips it."""

    cut: np.ndarray | None = None
    """(12,) touch inhibition of the coxa flexor, coxa entries only (beyond the paper,
    ``ModulationConfig.protract_cut``); all 0 (the paper's eq. 4) skips it."""

    def __post_init__(self):
        for name in ("kappa", "search", "stance", "cut"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.zeros(np.shape(self.gain)))

    @classmethod
    def stack(cls, mods: list["Modulation"]) -> "Modulation":
        """B members' constants with the batch axis first: (B, 12) arrays, theta1 and theta2 (B, 1)."""
        return cls(
            sigma_e=np.stack([m.sigma_e for m in mods]),
            sigma_f=np.stack([m.sigma_f for m in mods]),
            gain=np.stack([m.gain for m in mods]),
            p_rest=np.stack([m.p_rest for m in mods]),
            theta1=np.array([[m.theta1] for m in mods]),
            theta2=np.array([[m.theta2] if np.ndim(m.theta2) == 0 else m.theta2 for m in mods]),
            kappa=np.stack([m.kappa for m in mods]),
            search=np.stack([m.search for m in mods]),
            stance=np.stack([m.stance for m in mods]),
            cut=np.stack([m.cut for m in mods]),
        )

    @classmethod
    def from_config(cls, cfg: ModulationConfig) -> "Modulation":
        return cls(
            sigma_e=per_joint(cfg.sigma_e) * sweep_scale(cfg.coxa_sweep),
            sigma_f=per_joint(cfg.sigma_f) * sweep_scale(cfg.coxa_sweep),
            gain=per_joint(cfg.gain),
            p_rest=rest_pose(cfg),
            theta1=cfg.theta1,
            theta2=cfg.theta2 if cfg.theta2_coxa is None else np.repeat([cfg.theta2_coxa, cfg.theta2], 6),
            kappa=per_joint(cfg.kappa),
            search=np.repeat([0.0, cfg.search], 6),
            stance=np.r_[per_leg(cfg.stance_retract), np.zeros(6)],
            cut=np.r_[per_leg(cfg.protract_cut), np.zeros(6)],
        )


COXA, FEMUR = slice(0, 6), slice(6, 12)


def phase_control(a_e: np.ndarray, a_f: np.ndarray, touch: np.ndarray, mod: Modulation,
                  out: np.ndarray | None = None) -> np.ndarray:
    """Combined phase control a (..., 12), eq. (4)-(5), into ``out`` if given.

    a_e, a_f: (..., 12) motor RBF activations; touch: (..., 6) foot contacts of legs 1..6. The femur
    extensor (descend) is inhibited by touch: h(a^e - x_touch). With a peak threshold kappa > 0 (beyond
    the paper) each activation first becomes h(a - kappa) / (1 - kappa): only its peak moves the joint. With
    a search level rho > 0 (beyond the paper) the femur extensor is h(max(a^e, rho) - x_touch): a foot that
    is off the ground outside its lift is pushed back down, so that a stance foot the body's rocking
    unloads does not hang in the air as a step of its own. With a stance reflex (beyond the paper) the coxa of
    a foot on the ground retracts at least with rho_c and is not protracted (``stance_reflex``).
    """
    if mod.kappa.any():
        a_e, a_f = peak(a_e, mod.kappa), peak(a_f, mod.kappa)
    if mod.stance.any() or mod.cut.any():
        a_e, a_f = stance_reflex(a_e, a_f, touch, mod)
    if out is None:
        out = np.empty_like(a_e)
    ext = out
    ext[...] = a_e
    if mod.search.any():  # h(max(a^e, rho) - x_touch): an airborne foot is always pushed down a little
        np.maximum(ext[..., FEMUR], mod.search[..., FEMUR], out=ext[..., FEMUR])
        np.subtract(ext[..., FEMUR], touch, out=ext[..., FEMUR])
    else:
        np.subtract(a_e[..., FEMUR], touch, out=ext[..., FEMUR])
    np.maximum(ext[..., FEMUR], 0.0, out=ext[..., FEMUR])
    ext *= mod.sigma_e
    ext += a_f * mod.sigma_f
    return ext


def stance_reflex(a_e: np.ndarray, a_f: np.ndarray, touch: np.ndarray, mod: Modulation) -> tuple[np.ndarray, np.ndarray]:
    """The coxa's activations of a foot on the ground (beyond the paper): the extensor (retraction) at least
    rho_c, max(a^e, rho_c x_touch), and the flexor (protraction) inhibited as eq. (5) inhibits the femur's
    descend, h(a^f - c x_touch); new arrays, the femur entries unchanged."""
    a_e, a_f = a_e.copy(), a_f.copy()
    np.maximum(a_e[..., COXA], mod.stance[..., COXA] * touch, out=a_e[..., COXA])
    a_f[..., COXA] = np.maximum(a_f[..., COXA] - mod.cut[..., COXA] * touch, 0.0)
    return a_e, a_f


def peak(a: np.ndarray, kappa: np.ndarray) -> np.ndarray:
    """h(a - kappa) / (1 - kappa): the part of activations a above kappa, rescaled so that 1 stays 1."""
    return np.maximum(a - kappa, 0.0) / (1.0 - kappa)


def velocity(a: np.ndarray, p: np.ndarray, mod: Modulation, out: np.ndarray | None = None) -> np.ndarray:
    """nu (..., 12), eq. (6): a [1 - min(theta1 |p_rest - p|, 1)] + theta2 (p_rest - p); p in degrees."""
    off = mod.p_rest - p
    damp = np.abs(off)
    damp *= mod.theta1
    np.minimum(damp, 1.0, out=damp)
    np.subtract(1.0, damp, out=damp)
    out = np.multiply(a, damp, out=out)
    off *= mod.theta2
    out += off
    return out


def advance(p: np.ndarray, nu: np.ndarray, mod: Modulation) -> np.ndarray:
    """p[t+1] = p[t] + G * nu[t] (degrees)."""
    return p + mod.gain * nu

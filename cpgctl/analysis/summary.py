"""Summaries of a training log: the numbers `cpgctl train` prints and the report tabulates."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass

import numpy as np

from cpgctl.analysis import metrics

#: Final overlap bounds of the paper (Sec. V-B, protocol §6).
PAPER_OVERLAP = {"sensory": (0.917, 0.999), "extensor": (0.995, 0.999), "flexor": (0.995, 0.999)}
TRIPOD_GROUPS = ([0, 5, 2], [1, 4, 3])  # legs {1,6,3} and {2,5,4}, 0-based

TRAIN_NAMES = [
    "time", "sensory_rbf/a", "motor_rbf/a_e", "motor_rbf/a_f", "targets/d_e", "targets/d_f",
    "robot/contact", "robot/base_pos", "robot/quat",
]


def roll_pitch_deg(quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Torso roll (about its forward x-axis) and pitch (about y) in degrees from quaternions (..., 4)
    (w, x, y, z), the z-y-x Euler angles: 0 for a level torso whatever its heading."""
    w, x, y, z = (quat[..., i].astype(float) for i in range(4))
    roll = np.degrees(np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
    pitch = np.degrees(np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0)))
    return roll, pitch


def sensory_targets(d_e: np.ndarray) -> np.ndarray:
    """Targets of the sensory RBF neurons (i, j): d^e_j for every sensor i, (T, 18, 12)."""
    return np.broadcast_to(d_e[:, None, :], (len(d_e), 18, d_e.shape[1]))


@dataclass(frozen=True)
class Overlap:
    """(min, max) of the final overlap peaks of one kind of neuron (protocol §6)."""

    min: float
    max: float


@dataclass(frozen=True)
class TrainSummary:
    """The end-of-run numbers of a training log (speeds m/s, angles degrees, lengths m, time s).

    Stored in the log's ``summary`` attribute as one flat JSON object (``to_json``): the overlap of
    kind k as ``overlap_<k>_min`` / ``overlap_<k>_max``, every other field under its own name.

    Stepping (issue 15): per leg the touch-downs per gait cycle and the phase concentration R of its
    touch-downs; a leg is clean when it steps once per cycle (0.9..1.1) at one phase (R >= 0.9), the
    gait steps cleanly when all six are, and ``gait_phase_error`` is over the clean legs only (NaN if
    none); ``gait_phase_error_all_legs`` is the mean over every leg, which a double-stepping or dragging
    leg does not raise.
    """

    duration: float
    overlap: dict[str, Overlap]  # kind -> range, the kinds of PAPER_OVERLAP
    net_speed: float
    forward_speed: float
    straightness: float
    heading_change: float
    final_heading: float
    torso_height: float
    contact_phases: list[float]  # legs 1..6, relative to leg 1
    steps_per_cycle: list[float]  # legs 1..6, touch-downs per gait cycle
    phase_concentration: list[float]  # legs 1..6, R of the touch-down phases (leg 1: 1 by construction)
    clean_legs: list[bool]  # legs 1..6: once per cycle at one phase
    steps_cleanly: bool  # every leg clean
    gait_phase_error: float  # over the clean legs
    gait_phase_error_all_legs: float
    duty_factor: list[float]
    tripod_spread: float
    tripod_antiphase: float
    roll_max: float  # largest |torso roll|, degrees
    pitch_max: float  # largest |torso pitch|, degrees

    def to_json(self) -> str:
        flat = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "overlap"}
        for kind, o in self.overlap.items():
            flat[f"overlap_{kind}_min"], flat[f"overlap_{kind}_max"] = o.min, o.max
        return json.dumps(flat)

    @classmethod
    def from_json(cls, text: str) -> TrainSummary:
        """The summary of ``to_json`` (every release from 0.1 writes the same fields)."""
        flat = json.loads(text)
        overlap = {kind: Overlap(flat.pop(f"overlap_{kind}_min"), flat.pop(f"overlap_{kind}_max"))
                   for kind in PAPER_OVERLAP}
        return cls(overlap=overlap, **flat)


def train_summary(arrays: dict, config: dict, last: float = 50.0) -> TrainSummary:
    """Overlap ranges, speed, straightness, torso height and foot-contact phases over the last ``last`` s."""
    time = arrays["time"]
    period = config["gait"]["period"]
    d_e, d_f = arrays["targets/d_e"], arrays["targets/d_f"]
    neurons = {"sensory": (arrays["sensory_rbf/a"], sensory_targets(d_e)),
               "extensor": (arrays["motor_rbf/a_e"], d_e), "flexor": (arrays["motor_rbf/a_f"], d_f)}
    overlap = {kind: Overlap(*metrics.overlap_range(a, d, time, last)) for kind, (a, d) in neurons.items()}
    base = arrays["robot/base_pos"].astype(float)
    yaw = metrics.yaw_deg(arrays["robot/quat"])
    contact = arrays["robot/contact"]
    phases = metrics.contact_phases(contact, time, 0, last)
    target = metrics.target_phases({int(k): v for k, v in config["gait"]["swing_start"].items()})
    steps = metrics.steps_per_cycle(contact, time, period, last)
    concentration = metrics.phase_concentration(contact, time, 0, last)
    clean = metrics.clean_legs(steps, concentration)
    g1, g2 = TRIPOD_GROUPS
    roll, pitch = roll_pitch_deg(arrays["robot/quat"][metrics.tail(time, last)])
    return TrainSummary(
        duration=float(time[-1] + (time[1] - time[0] if len(time) > 1 else 0.0)),
        overlap=overlap,
        net_speed=metrics.net_speed(base, time, last),
        forward_speed=metrics.forward_speed(base, yaw, time, last),
        straightness=metrics.straightness(base, time, period, last),
        heading_change=metrics.turn(yaw, time, last),
        final_heading=float(yaw[-1]),
        torso_height=float(base[metrics.tail(time, last), 2].mean()),
        contact_phases=[float(p) for p in phases],
        steps_per_cycle=[float(v) for v in steps],
        phase_concentration=[float(v) for v in concentration],
        clean_legs=[bool(v) for v in clean],
        steps_cleanly=bool(clean.all()),
        gait_phase_error=metrics.gait_phase_error(phases, target, clean),
        gait_phase_error_all_legs=metrics.gait_phase_error(phases, target),
        duty_factor=[float(v) for v in metrics.duty_factor(contact, time, last)],
        tripod_spread=max(metrics.group_spread(phases, g1), metrics.group_spread(phases, g2)),
        tripod_antiphase=metrics.circ_diff_deg(metrics.circ_mean_deg(phases[g1]), metrics.circ_mean_deg(phases[g2])),
        roll_max=float(np.abs(roll).max()) if len(roll) else float("nan"),
        pitch_max=float(np.abs(pitch).max()) if len(pitch) else float("nan"),
    )


def format_train_summary(s: TrainSummary, gait: str) -> list[str]:
    """The lines ``cpgctl train`` prints."""
    lines = []
    for kind, (lo, hi) in PAPER_OVERLAP.items():
        lines.append(f"overlap {kind:8s} [{s.overlap[kind].min:.3f}, {s.overlap[kind].max:.3f}]"
                     f"   paper [{lo:.3f}, {hi:.3f}]")
    lines.append(
        f"walking (last 50 s): net {100 * s.net_speed:.1f} cm/s, along its heading {100 * s.forward_speed:.1f} cm/s, "
        f"straightness {s.straightness:.2f}, turn {s.heading_change:.0f} deg, torso {100 * s.torso_height:.1f} cm"
    )
    ph = ", ".join("nan" if np.isnan(p) else f"{p:.0f}" for p in s.contact_phases)
    lines.append(f"touch-down phase vs leg 1 (deg, legs 1..6): {ph}")
    lines += stepping_lines(s, gait)
    if gait == "tripod":
        lines.append(f"tripod groups: spread {s.tripod_spread:.0f} deg (<= 30), apart {s.tripod_antiphase:.0f} deg (>= 150)")
    return lines


def _legs(values: list[float], fmt: str) -> str:
    return ", ".join("nan" if np.isnan(v) else format(v, fmt) for v in values)


def stepping_lines(s: TrainSummary, gait: str) -> list[str]:
    """Per-leg steps per cycle and R, whether the gait steps cleanly, the phase error over the clean legs and
    the torso's largest roll and pitch."""
    lo, hi = metrics.STEPS_PER_CYCLE
    bad = [f"leg {k}: {n:.2f} steps/cycle, R {r:.2f}" for k, (n, r, ok)
           in enumerate(zip(s.steps_per_cycle, s.phase_concentration, s.clean_legs), 1) if not ok]
    clean = sum(s.clean_legs)
    error = "no clean leg" if not clean else f"over the {clean} clean legs {s.gait_phase_error:.0f} deg"
    return [
        f"steps per cycle (legs 1..6): {_legs(s.steps_per_cycle, '.2f')}; "
        f"touch-down R (in leg 1's strides): {_legs(s.phase_concentration, '.2f')}",
        f"steps cleanly ({lo:g}..{hi:g} steps per cycle, R >= {metrics.MIN_CONCENTRATION:g}): "
        + ("yes" if s.steps_cleanly else "no (" + "; ".join(bad) + ")"),
        f"phase error to the {gait} pattern: {error} (over all six legs: "
        f"{s.gait_phase_error_all_legs:.0f} deg); torso roll within {s.roll_max:.1f} deg, pitch within "
        f"{s.pitch_max:.1f} deg",
    ]

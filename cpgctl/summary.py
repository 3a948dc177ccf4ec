"""Summaries of a training log: the numbers `cpgctl train` prints and the report tabulates."""

from __future__ import annotations

import numpy as np

from cpgctl import metrics

#: Final overlap bounds of the paper (Sec. V-B, SPEC 6).
PAPER_OVERLAP = {"sensory": (0.917, 0.999), "extensor": (0.995, 0.999), "flexor": (0.995, 0.999)}
TRIPOD_GROUPS = ([0, 5, 2], [1, 4, 3])  # legs {1,6,3} and {2,5,4}, 0-based

TRAIN_NAMES = [
    "time", "sensory_rbf/a", "motor_rbf/a_e", "motor_rbf/a_f", "targets/d_e", "targets/d_f",
    "robot/contact", "robot/base_pos", "robot/quat",
]


def sensory_targets(d_e: np.ndarray) -> np.ndarray:
    """Targets of the sensory RBF neurons (i, j): d^e_j for every sensor i, (T, 18, 12)."""
    return np.broadcast_to(d_e[:, None, :], (len(d_e), 18, d_e.shape[1]))


def train_summary(arrays: dict, config: dict, last: float = 50.0) -> dict:
    """Overlap ranges, speed, straightness, torso height and foot-contact phases over the last ``last`` s."""
    time = arrays["time"]
    period = config["gait"]["period"]
    d_e, d_f = arrays["targets/d_e"], arrays["targets/d_f"]
    out: dict = {"duration": float(time[-1] + (time[1] - time[0] if len(time) > 1 else 0.0))}
    for kind, a, d in (
        ("sensory", arrays["sensory_rbf/a"], sensory_targets(d_e)),
        ("extensor", arrays["motor_rbf/a_e"], d_e),
        ("flexor", arrays["motor_rbf/a_f"], d_f),
    ):
        out[f"overlap_{kind}_min"], out[f"overlap_{kind}_max"] = metrics.overlap_range(a, d, time, last)
    base = arrays["robot/base_pos"].astype(float)
    out["net_speed"] = metrics.net_speed(base, time, last)
    yaw = metrics.yaw_deg(arrays["robot/quat"])
    out["forward_speed"] = metrics.forward_speed(base, yaw, time, last)
    out["straightness"] = metrics.straightness(base, time, period, last)
    out["heading_change"] = metrics.turn(yaw, time, last)
    out["final_heading"] = float(yaw[-1])
    out["torso_height"] = float(base[metrics.tail(time, last), 2].mean())
    contact = arrays["robot/contact"]
    phases = metrics.contact_phases(contact, time, 0, last)
    out["contact_phases"] = [float(p) for p in phases]
    target = metrics.target_phases({int(k): v for k, v in config["gait"]["swing_start"].items()})
    out["gait_phase_error"] = metrics.gait_phase_error(phases, target)
    out["duty_factor"] = [float(v) for v in metrics.duty_factor(contact, time, last)]
    g1, g2 = TRIPOD_GROUPS
    out["tripod_spread"] = max(metrics.group_spread(phases, g1), metrics.group_spread(phases, g2))
    out["tripod_antiphase"] = metrics.circ_diff_deg(
        metrics.circ_mean_deg(phases[g1]), metrics.circ_mean_deg(phases[g2])
    )
    return out


def format_train_summary(s: dict, gait: str) -> list[str]:
    lines = []
    for kind, (lo, hi) in PAPER_OVERLAP.items():
        lines.append(
            f"overlap {kind:8s} [{s[f'overlap_{kind}_min']:.3f}, {s[f'overlap_{kind}_max']:.3f}]"
            f"   paper [{lo:.3f}, {hi:.3f}]"
        )
    lines.append(
        f"walking (last 50 s): net {100 * s['net_speed']:.1f} cm/s, along its heading {100 * s['forward_speed']:.1f} cm/s, "
        f"straightness {s['straightness']:.2f}, turn {s['heading_change']:.0f} deg, torso {100 * s['torso_height']:.1f} cm"
    )
    ph = ", ".join("nan" if np.isnan(p) else f"{p:.0f}" for p in s["contact_phases"])
    lines.append(f"touch-down phase vs leg 1 (deg, legs 1..6): {ph}; mean error to the {gait} pattern {s['gait_phase_error']:.0f} deg")
    if gait == "tripod":
        lines.append(f"tripod groups: spread {s['tripod_spread']:.0f} deg (<= 30), apart {s['tripod_antiphase']:.0f} deg (>= 150)")
    return lines

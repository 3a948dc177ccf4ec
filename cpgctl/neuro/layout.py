"""The controller's sizes and array layouts: the 240 RBF neurons as one population, and a record row's fields.
Shared by the numpy controller (``cpgctl.neuro.controller``) and its compiled twin (``cpgctl.neuro.kernel``)."""

from __future__ import annotations

import numpy as np

N_SENS, N_MOT = 18, 12
N_RBF = N_SENS * N_MOT + 2 * N_MOT
"""The 240 RBF neurons as one population: sensory (i, j) in row-major order, then motor (j, e/f)."""
RBF_CPG = np.concatenate([np.repeat(np.arange(N_SENS), N_MOT), N_SENS + np.repeat(np.arange(N_MOT), 2)])
"""(240,) the CPG (of the 30: 18 sensory, then 12 motor) each RBF neuron reads."""
RBF_TARGET = np.concatenate([np.tile(np.arange(N_MOT), N_SENS), np.arange(2 * N_MOT).reshape(2, N_MOT).T.ravel()])
"""(240,) the target (of d = [d^e, d^f], 24) that trains each RBF neuron: d^e_j for sensory (i, j)."""


#: Layout of a record row (B, RECORD_SIZE): name -> (start, row shape). x and c are adjacent: they are
#: the 30 CPGs' inputs. a_rbf holds the 240 activations, a_e / a_f interleaved at its end.
RECORD = {"x": (0, (18,)), "c": (18, (12,)), "y": (30, (30, 4)), "a_rbf": (150, (N_RBF,)), "a": (390, (12,)),
          "nu": (402, (12,)), "p": (414, (12,))}
RECORD_SIZE = 426


def record_field(rec: np.ndarray, name: str) -> np.ndarray:
    """A logged quantity as a view of record rows rec (..., RECORD_SIZE): the names of ``StepRecord``."""
    if name in ("y_sens", "y_mot", "a_sens", "a_e", "a_f"):
        start = RECORD["y"][0] if name.startswith("y") else RECORD["a_rbf"][0]
        view = {
            "y_sens": (start, 72, (18, 4)), "y_mot": (start + 72, 48, (12, 4)),
            "a_sens": (start, 216, (18, 12)), "a_e": (start + 216, 24, (12, 2)), "a_f": (start + 216, 24, (12, 2)),
        }[name]
        out = rec[..., view[0]:view[0] + view[1]].reshape(*rec.shape[:-1], *view[2])
        return out[..., {"a_e": 0, "a_f": 1}[name]] if name in ("a_e", "a_f") else out
    start, shape = RECORD[name]
    return rec[..., start:start + int(np.prod(shape))].reshape(*rec.shape[:-1], *shape)

"""The paper's Fig. 7 validation flow, and the same for the analytic inverse.

target current -> Bouc-Wen -> target force -> inverse -> predicted current ->
Bouc-Wen -> predicted force. The hysteresis state depends on the motion only,
so the predicted force on the same motion is c0(I) v + k0 x + alpha(I) z.
Reported: current RMSE [A], force error rms [N] and in % of the force rms.
"""
from __future__ import annotations

import numpy as np

from ..anfis.inverse import INPUT_KINDS, end_current, loop_inputs
from ..anfis.model import ANFIS
from ..models.bouc_wen import BoucWenParams
from ..models.plant import current_for_force
from ..outputs import save_figure
from .data import DataSet


def forces(p: BoucWenParams, d: DataSet, current: np.ndarray) -> np.ndarray:
    """The damper model's force [N] on a data set's motion (x [m], v [m/s], z [mm]) at ``current`` [A]."""
    i = np.clip(current, 0.0, p.current_max)
    c0 = p.c0_poly[0] + i * (p.c0_poly[1] + i * p.c0_poly[2])
    al = p.alpha_poly[0] + i * (p.alpha_poly[1] + i * p.alpha_poly[2])
    return c0 * 1000.0 * d.v + p.k0 * (1000.0 * d.x - p.x0) + al * d.z


def figures(p: BoucWenParams, d: DataSet, i_pred: np.ndarray) -> dict:
    """Current RMSE [A] and force errors [N] (rms, relative) of predicted currents on a data set."""
    f_pred = forces(p, d, i_pred)
    f_err = f_pred - d.f
    f_rms = float(np.sqrt(np.mean(d.f**2)))
    return {"current_rmse": float(np.sqrt(np.mean((i_pred - d.y) ** 2))),
            "force_error_rms": float(np.sqrt(np.mean(f_err**2))),
            "force_error_pct": 100.0 * float(np.sqrt(np.mean(f_err**2))) / f_rms,
            "force_rms": f_rms}


def anfis_figures(p: BoucWenParams, model: ANFIS, d: DataSet) -> dict:
    """:func:`figures` of a paper-input network's currents on a data set."""
    return figures(p, d, model.predict(d.U))


def loop_currents(p: BoucWenParams, model: ANFIS, d: DataSet) -> np.ndarray:
    """The currents a loop-trained model (:mod:`.loop`: envelope or state inputs) gives on a paper data set
    at its true state: the envelope's ends explicitly, the network inside (as :class:`.inverse.LoopInverse`)."""

    kind = next(k for k, names in INPUT_KINDS.items() if tuple(model.input_names) == names)
    i = np.empty(len(d.y))
    inner, rows = [], []
    for k, (x, v, z, f) in enumerate(zip(d.x, d.v, d.z, d.f)):
        e = end_current(p, x, v, z, f)
        if e is None:
            inner.append(k)
            rows.append(loop_inputs(p, x, v, z / p.z_sat, f, kind))
        else:
            i[k] = e
    if inner:
        i[inner] = model.predict(np.array(rows, float))
    return i


def is_loop_model(model: ANFIS) -> bool:
    """Whether a network takes one of the loop's input sets (:mod:`mrseat.training.loop`) rather than the paper's."""
    return tuple(model.input_names) in INPUT_KINDS.values()


def currents(p: BoucWenParams, model: ANFIS, d: DataSet) -> np.ndarray:
    """A model's currents [A] on a paper data set: on the paper's inputs, or the loop model's at the true state."""
    return loop_currents(p, model, d) if is_loop_model(model) else model.predict(d.U)


def model_figures(p: BoucWenParams, model: ANFIS, d: DataSet) -> dict:
    """Fig. 7 figures of any model on a paper data set."""
    return figures(p, d, currents(p, model, d))


def analytic_figures(p: BoucWenParams, d: DataSet) -> dict:
    """:func:`figures` of the analytic inverse on a data set (the baseline a network must beat)."""
    i = np.array([current_for_force(p, f, 1000.0 * x, 1000.0 * v, z) for f, x, v, z in zip(d.f, d.x, d.v, d.z)])
    return figures(p, d, i)


def baselines(train: DataSet, check: DataSet) -> dict:
    """What a network has to beat on measured data: the checking RMSE of the command of a constant (the
    training mean) and of a linear regression on the same inputs (least squares on the training set)."""
    A = np.column_stack([np.ones(len(train.y)), train.U])
    coef, *_ = np.linalg.lstsq(A, train.y, rcond=None)
    lin = np.column_stack([np.ones(len(check.y)), check.U]) @ coef
    rmse = lambda yp: float(np.sqrt(np.mean((yp - check.y) ** 2)))  # noqa: E731
    return {"constant": rmse(np.full(len(check.y), train.y.mean())), "linear regression": rmse(lin)}


def plot(p: BoucWenParams, model: ANFIS, d: DataSet, path, title: str, seconds: float = 2.0) -> None:
    """Fig. 8/9 style: (a) target vs predicted current, (b) target vs predicted force."""
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib only when a figure is drawn (about 0.5 s to import)
    import matplotlib.pyplot as plt

    n = min(len(d.y), int(seconds * d.fs))
    t = np.arange(n) / d.fs
    i_all = currents(p, model, d)
    i_pred = i_all[:n]
    f_pred = forces(p, d, i_all)[:n]
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(t, d.y[:n], label="target current")
    ax[0].plot(t, i_pred, "--", label="ANFIS current")
    ax[0].set_ylabel("current [A]")
    ax[0].legend(fontsize=8)
    ax[1].plot(t, d.f[:n], label="target force")
    ax[1].plot(t, f_pred, "--", label="force from ANFIS current")
    ax[1].set_ylabel("force [N]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(fontsize=8)
    ax[0].set_title(title)
    save_figure(fig, path)

"""The paper's Fig. 7 validation flow, and the same for the analytic inverse.

target current -> Bouc-Wen -> target force -> inverse -> predicted current ->
Bouc-Wen -> predicted force. The hysteresis state depends on the motion only,
so the predicted force on the same motion is c0(I) v + k0 x + alpha(I) z.
Reported: current RMSE [A], force error rms [N] and in % of the force rms.
"""
from __future__ import annotations

import numpy as np

from ..bouc_wen import BoucWenParams
from ..plant import current_for_force
from .data import DataSet
from .model import ANFIS


def forces(p: BoucWenParams, d: DataSet, current: np.ndarray) -> np.ndarray:
    i = np.clip(current, 0.0, p.current_max)
    c0 = p.c0_poly[0] + i * (p.c0_poly[1] + i * p.c0_poly[2])
    al = p.alpha_poly[0] + i * (p.alpha_poly[1] + i * p.alpha_poly[2])
    return c0 * 1000.0 * d.v + p.k0 * (1000.0 * d.x - p.x0) + al * d.z


def figures(p: BoucWenParams, d: DataSet, i_pred: np.ndarray) -> dict:
    f_pred = forces(p, d, i_pred)
    f_err = f_pred - d.f
    f_rms = float(np.sqrt(np.mean(d.f**2)))
    return {"current_rmse": float(np.sqrt(np.mean((i_pred - d.y) ** 2))),
            "force_error_rms": float(np.sqrt(np.mean(f_err**2))),
            "force_error_pct": 100.0 * float(np.sqrt(np.mean(f_err**2))) / f_rms,
            "force_rms": f_rms}


def anfis_figures(p: BoucWenParams, model: ANFIS, d: DataSet) -> dict:
    return figures(p, d, model.predict(d.U))


def analytic_figures(p: BoucWenParams, d: DataSet) -> dict:
    i = np.array([current_for_force(p, f, 1000.0 * x, 1000.0 * v, z) for f, x, v, z in zip(d.f, d.x, d.v, d.z)])
    return figures(p, d, i)


def plot(p: BoucWenParams, model: ANFIS, d: DataSet, path, title: str, seconds: float = 2.0) -> None:
    """Fig. 8/9 style: (a) target vs predicted current, (b) target vs predicted force."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = min(len(d.y), int(seconds * d.fs))
    t = np.arange(n) / d.fs
    i_pred = model.predict(d.U[:n])
    f_pred = forces(p, d, model.predict(d.U))[:n]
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
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)

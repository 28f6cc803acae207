"""Hybrid learning of an ANFIS (Jang 1993; MATLAB ``anfis``).

Each epoch:

1. forward pass with the premise (membership) parameters fixed, then the
   consequents by **regularised** least squares. At 2 kHz x'(k) ~ x'(k-1) and
   f(k) ~ f(k-1), so the design matrix is badly conditioned (condition number
   about 7e8 for 32 grid rules); plain least squares gives coefficients near
   1e14 and wild extrapolation. Ridge regression is used, with strength
   ``ridge`` relative to the mean diagonal of A^T A (option; 0 gives plain
   least squares via a pseudo-inverse);
2. backward pass: the gradient of the squared error with respect to the MF
   centres and widths, and a step of length ``step`` along it (normalised, as
   MATLAB's anfis). The step adapts as MATLAB's: x1.1 after 4 consecutive error
   decreases, x0.9 after two alternations of increase and decrease.

With checking data the parameters of the epoch with the lowest checking error
are kept. Training stops at the epoch limit or when the training RMSE reaches
``error_goal``. Deterministic: no randomness here (the clustering start takes a
seed).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from ..anfis.model import ANFIS
from ..errors import InputError

#: largest design matrix (samples x rules x (inputs + 1) doubles) a training may build [bytes]
MAX_DESIGN_BYTES = 2 * 1024**3


class TrainingDataError(InputError):
    """Training data or a structure that cannot be trained (one line naming the problem)."""


def check_training_data(U, y, names=None) -> None:
    """Refuse what hybrid learning cannot use: too few rows, non-finite or constant columns."""
    U = np.asarray(U, float)
    y = np.asarray(y, float)
    if U.ndim != 2 or len(U) != len(y):
        raise TrainingDataError(f"training inputs need shape (N, n) with N = {len(y)} targets, got {U.shape}")
    names = list(names or [f"input {j}" for j in range(U.shape[1])])
    if len(y) < 10 * (U.shape[1] + 1):
        raise TrainingDataError(f"only {len(y)} training samples for {U.shape[1]} inputs")
    for j in range(U.shape[1]):
        bad = np.flatnonzero(~np.isfinite(U[:, j]))
        if bad.size:
            raise TrainingDataError(f"training input {names[j]!r} has {bad.size} non-finite values (first at row "
                                    f"{int(bad[0])})")
        if np.ptp(U[:, j]) == 0.0:
            raise TrainingDataError(f"training input {names[j]!r} is constant ({U[0, j]:g}): a network cannot learn "
                                    "from it; give data where it varies or leave it out")
    bad = np.flatnonzero(~np.isfinite(y))
    if bad.size:
        raise TrainingDataError(f"the training target has {bad.size} non-finite values (first at row {int(bad[0])})")
    if np.ptp(y) == 0.0:
        raise TrainingDataError(f"the training target is constant ({y[0]:g}): nothing to learn")


def check_size(n_samples: int, n_rules: int, n_inputs: int) -> None:
    """Refuse a structure whose least-squares design matrix would not fit in memory."""
    need = n_samples * n_rules * (n_inputs + 1) * 8
    if need > MAX_DESIGN_BYTES:
        raise TrainingDataError(f"{n_rules} rules on {n_samples} samples need a {need / 1e9:.1f} GB design matrix "
                                f"(limit {MAX_DESIGN_BYTES / 1e9:.1f} GB): use fewer MFs per input or --clusters")


@dataclass
class TrainResult:
    model: ANFIS
    train_rmse: list = field(default_factory=list)
    check_rmse: list = field(default_factory=list)
    step: list = field(default_factory=list)
    best_epoch: int = 0
    seconds: float = 0.0


def _design(model: ANFIS, X: np.ndarray):
    W = model.firing(X)  # (N, R)
    Xa = np.hstack([np.ones((len(X), 1)), X])  # (N, n+1)
    A = (W[:, :, None] * Xa[:, None, :]).reshape(len(X), -1)
    return W, A


def solve_consequents(model: ANFIS, X: np.ndarray, y: np.ndarray, ridge: float) -> None:
    """Least squares for the consequents with relative ridge regularisation."""
    _, A = _design(model, X)
    G = A.T @ A
    b = A.T @ y
    if ridge > 0:
        lam = ridge * np.mean(np.diag(G))
        theta = np.linalg.solve(G + lam * np.eye(len(G)), b)
    else:
        theta = np.linalg.lstsq(A, y, rcond=None)[0]
    model.theta = theta.reshape(model.n_rules, model.n_inputs + 1)


def _premise_gradient(model: ANFIS, X: np.ndarray, y: np.ndarray):
    W = model.firing(X)
    F = model.rule_outputs(X)
    yp = np.sum(W * F, axis=1)
    e = yp - y
    G = e[:, None] * (F - yp[:, None]) * W  # dE/dlog(w_r) per sample
    gc = [np.zeros_like(c) for c in model.centers]
    gs = [np.zeros_like(s) for s in model.sigmas]
    for j in range(model.n_inputs):
        idx = model.mf_index[:, j]
        c = model.centers[j][idx]
        s = model.sigmas[j][idx]
        d = X[:, j:j + 1] - c[None]
        dc = np.sum(G * d / s[None] ** 2, axis=0)
        ds = np.sum(G * d**2 / s[None] ** 3, axis=0)
        np.add.at(gc[j], idx, dc)
        np.add.at(gs[j], idx, ds)
    return gc, gs


def rmse(model: ANFIS, X: np.ndarray, y: np.ndarray) -> float:
    """RMS error of the network's unclipped output on normalised inputs X against targets y (the output's unit)."""
    return float(np.sqrt(np.mean((model.predict_normalised(X, clip=False) - y) ** 2)))


def train(model: ANFIS, U: np.ndarray, y: np.ndarray, epochs: int = 30, U_check=None, y_check=None,
          ridge: float = 1e-4, step: float = 0.01, error_goal: float = 0.0, progress: bool = False,
          min_sigma: float = 0.05) -> TrainResult:
    """Hybrid learning; returns the best model (lowest checking error if checking data is given).

    Parameters
    ----------
    model : ANFIS
        initial structure (``ANFIS.grid`` or ``ANFIS.clusters``); trained in place
    U, y : training inputs (N, n) [raw units] and targets (N,)
    epochs : int
        epoch limit
    U_check, y_check : checking data (optional)
    ridge : float
        relative ridge strength for the consequents (0: plain least squares)
    step : float
        initial premise step length (normalised units)
    error_goal : float
        stop when the training RMSE is at or below this
    progress : bool
        a tqdm progress bar with the training and checking errors
    min_sigma : float
        lower bound of the MF widths (normalised units)
    """

    if epochs < 1:
        raise TrainingDataError("epochs must be at least 1")
    if ridge < 0:
        raise TrainingDataError("ridge must be >= 0")
    check_training_data(U, y, model.input_names)
    check_size(len(y), model.n_rules, model.n_inputs)
    t0 = time.perf_counter()
    X = model.normalise(U)
    y = np.asarray(y, float)
    Xc = model.normalise(U_check) if U_check is not None else None
    yc = np.asarray(y_check, float) if y_check is not None else None
    res = TrainResult(model)
    best = None
    best_err = np.inf
    history = []
    bar = tqdm(range(epochs), desc="ANFIS", unit="epoch", disable=not progress)
    for ep in bar:
        solve_consequents(model, X, y, ridge)
        err = rmse(model, X, y)
        cerr = rmse(model, Xc, yc) if Xc is not None else err
        res.train_rmse.append(err)
        res.check_rmse.append(cerr)
        res.step.append(step)
        if cerr < best_err:
            best_err = cerr
            best = ([c.copy() for c in model.centers], [s.copy() for s in model.sigmas], model.theta.copy())
            res.best_epoch = ep
        bar.set_postfix(train=f"{err:.4f}", check=f"{cerr:.4f}")
        if err <= error_goal or ep == epochs - 1:
            break
        # premise step, normalised gradient (MATLAB anfis)
        gc, gs = _premise_gradient(model, X, y)
        norm = np.sqrt(sum(float(np.sum(g * g)) for g in gc + gs))
        if norm > 0:
            for j in range(model.n_inputs):
                model.centers[j] = model.centers[j] - step * gc[j] / norm
                model.sigmas[j] = np.maximum(model.sigmas[j] - step * gs[j] / norm, min_sigma)
        # adaptive step size
        history.append(err)
        if len(history) >= 5 and all(history[-k] < history[-k - 1] for k in range(1, 5)):
            step *= 1.1
        if len(history) >= 5:
            d = np.sign(np.diff(history[-5:]))
            if np.all(d != 0) and np.all(d[1:] != d[:-1]):
                step *= 0.9
    bar.close()
    if best is None:  # every epoch's error was not finite: the data or the step made the fit diverge
        raise TrainingDataError("the fit diverged (no finite error in any epoch); lower --step or --ridge 0")
    model.centers, model.sigmas, model.theta = best
    res.seconds = time.perf_counter() - t0
    model.meta.update({"epochs_run": len(res.train_rmse), "best_epoch": res.best_epoch, "ridge": ridge,
                       "train_rmse": res.train_rmse[res.best_epoch], "check_rmse": res.check_rmse[res.best_epoch],
                       "train_seconds": res.seconds})
    return res

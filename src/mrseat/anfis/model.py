"""First-order Sugeno ANFIS with Gaussian membership functions.

Rule r fires with strength w_r = prod_j exp(-(x_j - c_rj)^2 / (2 s_rj^2)) on
the normalised inputs x_j = (u_j - mean_j) / scale_j, and the output is the
weighted mean of first-order consequents::

    y = sum_r wbar_r (theta_r0 + sum_j theta_rj x_j),   wbar_r = w_r / sum_q w_q

(paper Eqs. 4-9; Eq. 5 as printed squares twice -- the standard Gaussian
``exp(-(x - c)^2 / (2 sigma^2))`` of MATLAB's ``gaussmf`` is used.)

Membership functions can be shared between rules: ``mf_index[r, j]`` points
into the per-input parameter vectors, so a grid partition (every combination
of ``m_j`` MFs per input, MATLAB ``genfis1``) and a scatter partition (one MF
per rule and input, from clustering, MATLAB ``genfis2/3``) are the same class.

Inputs are clipped to the training range before evaluation (ANFIS
extrapolates badly; the firmware does the same) and the output to
[0, y_max]. The model saves to a versioned ``.npz`` file.
"""
from __future__ import annotations

import itertools
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError

FORMAT_VERSION = 1


class ModelFileError(InputError):
    """A model file is missing, of another version or inconsistent."""


@dataclass
class ANFIS:
    """An ANFIS model.

    Attributes
    ----------
    centers : list of ndarray
        per input j, the MF centres (normalised units)
    sigmas : list of ndarray
        per input j, the MF widths (normalised units)
    mf_index : ndarray (R, n) of int
        MF of input j used by rule r
    theta : ndarray (R, n + 1)
        consequents [bias, coefficient of x_1, ..., x_n]
    mean, scale : ndarray (n,)
        input normalisation x = (u - mean) / scale
    lo, hi : ndarray (n,)
        training range of the raw inputs (evaluation clips to it)
    y_max : float
        output clip [0, y_max]
    input_names : list of str
    meta : dict
        training settings and figures
    """

    centers: list
    sigmas: list
    mf_index: np.ndarray
    theta: np.ndarray
    mean: np.ndarray
    scale: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    y_max: float = 1.5
    input_names: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    @property
    def n_inputs(self) -> int:
        """Number of inputs."""
        return len(self.mean)

    @property
    def n_rules(self) -> int:
        """Number of rules."""
        return len(self.mf_index)

    # -- construction ----------------------------------------------------------------
    @classmethod
    def grid(cls, U: np.ndarray, n_mfs, y_max: float, names=None) -> "ANFIS":
        """Grid partition: ``n_mfs`` (int or one per input) MFs per input, evenly over the data range."""
        U = np.asarray(U, float)
        n = U.shape[1]
        m = [int(n_mfs)] * n if np.isscalar(n_mfs) else [int(k) for k in n_mfs]
        if len(m) != n or min(m) < 1:
            raise InputError("n_mfs needs one positive count per input")
        mean, scale, lo, hi = _normalisation(U)
        X = (U - mean) / scale
        centers, sigmas = [], []
        for j in range(n):
            a, b = X[:, j].min(), X[:, j].max()
            if m[j] == 1:
                centers.append(np.array([(a + b) / 2]))
                sigmas.append(np.array([max(b - a, 1e-3)]))
            else:
                c = np.linspace(a, b, m[j])
                centers.append(c)
                # neighbouring MFs cross at 0.5, as MATLAB's genfis1
                sigmas.append(np.full(m[j], (b - a) / (m[j] - 1) / (2 * np.sqrt(2 * np.log(2)))))
        idx = np.array(list(itertools.product(*[range(k) for k in m])), dtype=np.int64)
        return cls(centers, sigmas, idx, np.zeros((len(idx), n + 1)), mean, scale, lo, hi, float(y_max),
                   list(names or [f"u{j}" for j in range(n)]), {"partition": "grid", "n_mfs": m})

    @classmethod
    def clusters(cls, U: np.ndarray, n_rules: int, y_max: float, names=None, seed: int = 0,
                 iters: int = 50) -> "ANFIS":
        """Scatter partition from k-means clusters (one rule per cluster, MATLAB genfis3-like)."""
        U = np.asarray(U, float)
        n = U.shape[1]
        mean, scale, lo, hi = _normalisation(U)
        X = (U - mean) / scale
        rng = np.random.default_rng(seed)
        C = X[rng.choice(len(X), n_rules, replace=False)].copy()
        for _ in range(iters):  # Lloyd's algorithm
            d = ((X[:, None, :] - C[None]) ** 2).sum(-1)
            lab = d.argmin(1)
            for r in range(n_rules):
                if np.any(lab == r):
                    C[r] = X[lab == r].mean(0)
        d = ((X[:, None, :] - C[None]) ** 2).sum(-1)
        lab = d.argmin(1)
        S = np.empty_like(C)
        for r in range(n_rules):
            pts = X[lab == r]
            S[r] = np.maximum(pts.std(0) if len(pts) > 1 else 1.0, 0.1) * 1.5
        centers = [C[:, j].copy() for j in range(n)]
        sigmas = [S[:, j].copy() for j in range(n)]
        idx = np.tile(np.arange(n_rules)[:, None], (1, n))
        return cls(centers, sigmas, idx, np.zeros((n_rules, n + 1)), mean, scale, lo, hi, float(y_max),
                   list(names or [f"u{j}" for j in range(n)]), {"partition": "kmeans", "n_rules": n_rules})

    # -- evaluation -------------------------------------------------------------------
    def normalise(self, U) -> np.ndarray:
        """Raw inputs U (N, n) clipped to the training range and scaled to zero mean, unit scale."""
        U = np.clip(np.asarray(U, float), self.lo, self.hi)
        return (U - self.mean) / self.scale

    def firing(self, X: np.ndarray) -> np.ndarray:
        """Normalised firing strengths wbar (N, R) for normalised inputs X (N, n)."""
        logw = np.zeros((len(X), self.n_rules))
        for j in range(self.n_inputs):
            c = self.centers[j][self.mf_index[:, j]]
            s = self.sigmas[j][self.mf_index[:, j]]
            logw -= 0.5 * ((X[:, j:j + 1] - c[None]) / s[None]) ** 2
        logw -= logw.max(1, keepdims=True)
        w = np.exp(logw)
        return w / w.sum(1, keepdims=True)

    def rule_outputs(self, X: np.ndarray) -> np.ndarray:
        """Consequent of every rule (N, R)."""
        return self.theta[:, 0][None] + X @ self.theta[:, 1:].T

    def predict_normalised(self, X: np.ndarray, clip: bool = True) -> np.ndarray:
        """Output for normalised inputs X (N, n); clipped to [0, y_max] unless ``clip`` is False."""
        y = np.sum(self.firing(X) * self.rule_outputs(X), axis=1)
        return np.clip(y, 0.0, self.y_max) if clip else y

    def predict(self, U, clip: bool = True) -> np.ndarray:
        """Output for raw inputs U (N, n); inputs clipped to the training range, output to [0, y_max]."""
        return self.predict_normalised(self.normalise(U), clip)


def _normalisation(U: np.ndarray):
    mean = U.mean(0)
    scale = U.std(0)
    scale[scale == 0] = 1.0
    return mean, scale, U.min(0), U.max(0)


def save(model: ANFIS, path: str | Path) -> None:
    """Write a versioned ``.npz`` model file."""
    path = Path(path)
    arrays = {f"center_{j}": c for j, c in enumerate(model.centers)}
    arrays.update({f"sigma_{j}": s for j, s in enumerate(model.sigmas)})
    header = {"format": "mrseat-anfis", "version": FORMAT_VERSION, "n_inputs": model.n_inputs,
              "y_max": model.y_max, "input_names": model.input_names, "meta": model.meta}
    with path.open("wb") as f:
        np.savez(f, header=np.array(json.dumps(header)), mf_index=model.mf_index, theta=model.theta,
                 mean=model.mean, scale=model.scale, lo=model.lo, hi=model.hi, **arrays)


def is_model_file(path: str | Path) -> bool:
    """Whether ``path`` holds an mrseat ANFIS model (so that ``-o`` may overwrite it)."""
    try:
        load(path)
        return True
    except ModelFileError:
        return False


def load(path: str | Path) -> ANFIS:
    """Read a model file written by :func:`save`; any other file (empty, truncated, not a zip, another
    format or version) is a :class:`ModelFileError` naming the file."""

    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"model file not found: {path}")
    if path.stat().st_size == 0:
        raise ModelFileError(f"{path}: empty file, not an mrseat ANFIS model")
    try:
        z = np.load(path, allow_pickle=False)
        if not hasattr(z, "files"):
            raise InputError("a bare array, not a model archive")
        header = json.loads(str(z["header"]))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        reason = "truncated or not a zip archive" if isinstance(exc, (EOFError, zipfile.BadZipFile)) else exc
        raise ModelFileError(f"{path}: not an mrseat ANFIS model file ({reason})") from None
    if header.get("format") != "mrseat-anfis":
        raise ModelFileError(f"{path}: not an mrseat ANFIS model file")
    if header.get("version") != FORMAT_VERSION:
        raise ModelFileError(f"{path}: model format version {header.get('version')}, this mrseat reads "
                             f"{FORMAT_VERSION}; retrain or convert")
    try:
        n = int(header["n_inputs"])
        m = ANFIS([z[f"center_{j}"] for j in range(n)], [z[f"sigma_{j}"] for j in range(n)], z["mf_index"],
                  z["theta"], z["mean"], z["scale"], z["lo"], z["hi"], float(header["y_max"]),
                  list(header["input_names"]), dict(header["meta"]))
    except (KeyError, ValueError, TypeError, EOFError, zipfile.BadZipFile) as exc:
        raise ModelFileError(f"{path}: damaged model file (missing or unreadable {exc})") from None
    if m.theta.shape != (m.n_rules, n + 1) or m.mf_index.shape != (m.n_rules, n):
        raise ModelFileError(f"{path}: inconsistent array shapes")
    if not all(np.all(np.isfinite(a)) for a in (m.theta, m.mean, m.scale, m.lo, m.hi, *m.centers, *m.sigmas)):
        raise ModelFileError(f"{path}: non-finite parameters")
    return m

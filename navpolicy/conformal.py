"""Conformal bands: per command, an interval for v and one for w with a stated coverage.

Split conformal prediction (Angelopoulos & Bates, "A gentle introduction to conformal
prediction and distribution-free uncertainty quantification", 2021, section 1 and 2.3),
normalised by the policy's own error estimate (the locally weighted form, Lei et al. 2018;
Romano et al. 2019 for the adaptive idea). On n calibration states held out of training,
each with the expert's label y and the policy's command c, the score of component j
(v or w) is

    s_ij = |y_ij - c_ij| / sigma_i,        sigma_i = norm_i + floor

with norm the error estimate (the reference gap |v - v_ref| + |w - w_ref|, navpolicy/
reference.py; MC dropout's spread u_mc for a model without a reference) and floor a tenth of
its median over the calibration states, so a state where the estimate is 0 still gets a
band. The band's half-width for a new state is

    band_j = q_j * sigma,    q_j = the ceil((n + 1)(1 - alpha))-th smallest of s_1j ... s_nj

(the finite-sample correction: with exchangeable states, P(|y_j - c_j| <= band_j) >=
1 - alpha; q_j is infinite when that rank exceeds n). Each band is marginal, for its own
component; both hold at once for fewer states (the joint share is reported beside them).

Pure: numpy in, numpy out. The fitted `Bands` live in the model card's `conformal` section,
one per command source (`mc`, the MC-dropout mean; `ensemble`, the members' mean), written by
`wary conformal`, beside the weights they were fitted for (the network's and the
reference's weights_sha256: a file whose reference is replaced under the old card loses its
bands rather than keep wrong ones); navpolicy/inference.py reads them and the policy
publishes band_v, band_w.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

NORMALISERS = ("reference_gap", "spread")
COVERAGE = 0.90
FLOOR_FRACTION = 0.1      # of the calibration states' median normaliser


def conformal_quantile(scores: np.ndarray, alpha: float) -> float:
    """The ceil((n + 1)(1 - alpha))-th smallest of n scores; inf when that rank exceeds n."""
    scores = np.sort(np.asarray(scores, dtype=np.float64).ravel())
    n = len(scores)
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1), not {alpha}")
    rank = math.ceil((n + 1) * (1.0 - alpha) - 1e-9)     # the 1e-9: (n + 1)(1 - alpha) exact in decimals
    return math.inf if rank > n else float(scores[rank - 1])


@dataclass(frozen=True)
class Bands:
    """What the card records for one command source: q_v, q_w and the normaliser's floor."""
    coverage: float
    normaliser: str          # reference_gap or spread
    q_v: float
    q_w: float
    floor: float
    n: int                   # calibration states

    def sigma(self, norm: np.ndarray) -> np.ndarray:
        return np.asarray(norm, dtype=np.float64) + self.floor

    def half_widths(self, norm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(band_v, band_w): each state's half-width for v and for w, from its normaliser."""
        s = self.sigma(norm)
        return self.q_v * s, self.q_w * s

    def as_card(self) -> dict:
        return asdict(self)

    @classmethod
    def from_card(cls, card: dict) -> "Bands":
        bands = cls(float(card["coverage"]), str(card["normaliser"]), float(card["q_v"]), float(card["q_w"]),
                    float(card["floor"]), int(card["n"]))
        if bands.normaliser not in NORMALISERS:
            raise ValueError(f"normaliser must be one of {', '.join(NORMALISERS)}, not {bands.normaliser!r}")
        if not 0.0 < bands.coverage < 1.0:
            raise ValueError(f"coverage must be in (0, 1), got {bands.coverage}")
        for name in ("q_v", "q_w", "floor"):
            value = getattr(bands, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value}")
        if bands.floor <= 0 or bands.n < 1:
            raise ValueError(f"floor must be > 0 and n >= 1, got {bands.floor} and {bands.n}")
        return bands


def fit(commands: np.ndarray, labels: np.ndarray, norm: np.ndarray, normaliser: str,
        coverage: float = COVERAGE, floor_fraction: float = FLOOR_FRACTION) -> Bands:
    """Bands from n calibration states: commands and labels (n, 2), the normaliser (n,)."""
    residual = np.abs(np.asarray(commands, np.float64) - np.asarray(labels, np.float64))
    norm = np.asarray(norm, dtype=np.float64)
    if residual.shape != (len(norm), 2) or len(norm) == 0:
        raise ValueError(f"commands and labels must be (n, 2) for n = {len(norm)} > 0 normaliser values")
    floor = max(floor_fraction * float(np.median(norm)), 1e-9)
    sigma = norm + floor
    alpha = 1.0 - coverage
    q_v, q_w = (conformal_quantile(residual[:, j] / sigma, alpha) for j in range(2))
    if not (math.isfinite(q_v) and math.isfinite(q_w)):
        raise ValueError(f"{len(norm)} calibration states are too few for {coverage:.0%} bands "
                         f"(at least {math.ceil(coverage / (1 - coverage))})")
    return Bands(coverage, normaliser, q_v, q_w, floor, len(norm))


def covered(commands: np.ndarray, labels: np.ndarray, band_v: np.ndarray, band_w: np.ndarray) -> dict:
    """The shares of states whose label lies in the band: v, w, both; and the mean half-widths."""
    residual = np.abs(np.asarray(commands, np.float64) - np.asarray(labels, np.float64))
    in_v, in_w = residual[:, 0] <= band_v, residual[:, 1] <= band_w
    return {"v": float(in_v.mean()), "w": float(in_w.mean()), "both": float((in_v & in_w).mean()),
            "width_v": float(np.mean(band_v)), "width_w": float(np.mean(band_w)), "states": int(len(residual))}

"""The project's own GMM and DTW against the libraries that could replace them, measured.

``rehabgp.motion.gmm.GaussianMixture`` (EM with the time-segment initialisation GMR uses) is
compared with scikit-learn's ``GaussianMixture`` (k-means++ initialisation, and started from the
same time segments) on the data GMR is fitted to: the embedded default's demonstrations, each body
part's robot angles against normalised time, standardised. Each fit is judged by its speed, its
final mean log-likelihood per point, and the error of its GMR mean on a left-out demonstration
(the criterion ``imitation.n_components=cv`` uses). ``rehabgp.motion.alignment.dtw`` is compared
with dtaidistance's C DTW on sequence lengths of the KERAAL pairing (a Kinect recording against a
Poppy program, both sides a few hundred to a few thousand frames): speed, and how far the
library's path is from the optimum of the project's cost (the sum of Euclidean frame distances;
dtaidistance minimises the sum of *squared* distances, another path).

Run: ``python benchmarks/libraries.py [--seed S] [--repeats R] [--quick] [--json PATH]`` (needs the ``bench``
extra: scikit-learn, dtaidistance). One JSON document on stdout.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import emit_json  # noqa: E402

from rehabgp.data.synthetic import ROBOT_MOTORS, generate_dataset  # noqa: E402
from rehabgp.motion.alignment import dtw, resample  # noqa: E402
from rehabgp.motion.gmm import GaussianMixture  # noqa: E402
from rehabgp.motion.gmr import GaussianMixtureRegression  # noqa: E402

PARTS = {"left_arm": ["l_shoulder_y", "l_shoulder_x", "l_arm_z", "l_elbow_y"],
         "right_arm": ["r_shoulder_y", "r_shoulder_x", "r_arm_z", "r_elbow_y"],
         "spine": ["abs_y", "abs_x", "abs_z", "bust_y", "bust_x"]}
COMPONENTS = (4, 8, 12, 20)
DTW_LENGTHS = ((200, 300), (600, 400), (1200, 800), (1800, 1200))


def _timed(fn: Callable[[], Any], repeats: int) -> tuple[Any, float]:
    """The last result of ``fn`` and its median wall time over ``repeats`` calls, seconds."""
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return result, float(np.median(times))


def _demonstrations(seed: int) -> dict[tuple[str, str], list[np.ndarray]]:
    """Per (exercise, part): the therapist's correct demonstrations' robot angles, resampled to one length."""
    data = generate_dataset(seed=seed)
    out: dict[tuple[str, str], list[np.ndarray]] = {}
    for exercise in data.exercises:
        seqs = data.select(role="therapist", label="correct", exercise=exercise, split="train")
        length = int(np.mean([s.robot.frames.shape[0] for s in seqs]))
        for part, motors in PARTS.items():
            cols = [ROBOT_MOTORS.index(m) for m in motors]
            out[(exercise, part)] = [resample(s.robot.frames[:, cols], length) for s in seqs]
    return out


def _rows(trajs: list[np.ndarray], mean: np.ndarray, std: np.ndarray) -> list[np.ndarray]:
    return [np.column_stack([np.linspace(0.0, 1.0, t.shape[0]), (t - mean) / std]) for t in trajs]


def _time_segments(X: np.ndarray, k: int) -> dict[str, np.ndarray]:
    """scikit-learn's initial weights, means and precisions from the time segments rehabgp's EM starts from."""
    order = np.argsort(X[:, 0], kind="stable")
    segments = np.array_split(order, k)
    reg = 1e-6 * np.eye(X.shape[1])
    covs = [np.cov(X[seg].T, bias=True) + reg for seg in segments]
    return {"weights_init": np.array([len(seg) for seg in segments]) / X.shape[0],
            "means_init": np.array([X[seg].mean(axis=0) for seg in segments]),
            "precisions_init": np.array([np.linalg.inv(c) for c in covs])}


def _fit_sklearn(X: np.ndarray, k: int, init: str, seed: int):
    from sklearn.mixture import GaussianMixture as SkMixture

    kwargs = dict(n_components=k, covariance_type="full", reg_covar=1e-6, max_iter=200, tol=1e-6,
                  random_state=seed)
    if init == "time":
        kwargs.update(_time_segments(X, k))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sk = SkMixture(**kwargs).fit(X)
    converged_warning = any("converge" in str(w.message).lower() for w in caught)
    return GaussianMixture.from_params(sk.weights_, sk.means_, sk.covariances_), converged_warning


def _gmr_error(gmm: GaussianMixture, held_out: np.ndarray) -> float:
    mean, _ = GaussianMixtureRegression(gmm, in_dims=(0,)).predict(held_out[:, 0])
    return float(((mean - held_out[:, 1:]) ** 2).mean())


def compare_gmm(seed: int, repeats: int, components: tuple[int, ...] = COMPONENTS,
                max_cases: int | None = None) -> dict[str, Any]:
    """Own EM against scikit-learn on every (exercise, part, K), leave-one-demonstration-out.

    :param max_cases: stop after this many (exercise, part) cases (``None``: all nine).
    """
    methods = ("rehabgp_time", "sklearn_kmeans", "sklearn_time")
    totals = {m: {"seconds": 0.0, "loglik_per_point": [], "gmr_mse": [], "warnings": 0} for m in methods}
    cases = 0
    for (exercise, part), trajs in list(_demonstrations(seed).items())[:max_cases]:
        stacked = np.vstack(trajs)
        mean, std = stacked.mean(axis=0), stacked.std(axis=0)
        rows = _rows(trajs, mean, np.where(std > 0, std, 1.0))
        for k in components:
            for i, held_out in enumerate(rows):
                train = np.vstack([r for j, r in enumerate(rows) if j != i])
                fits = {
                    "rehabgp_time": lambda: (GaussianMixture(k, init="time", seed=seed).fit(train), False),
                    "sklearn_kmeans": lambda: _fit_sklearn(train, k, "kmeans", seed),
                    "sklearn_time": lambda: _fit_sklearn(train, k, "time", seed),
                }
                for name, fit in fits.items():
                    (gmm, warned), seconds = _timed(fit, repeats)
                    entry = totals[name]
                    entry["seconds"] += seconds
                    entry["loglik_per_point"].append(gmm.log_likelihood(train) / train.shape[0])
                    entry["gmr_mse"].append(_gmr_error(gmm, held_out))
                    entry["warnings"] += int(warned)
                cases += 1
    summary = {}
    for name, entry in totals.items():
        summary[name] = {"seconds_total": round(entry["seconds"], 3),
                         "loglik_per_point_mean": round(float(np.mean(entry["loglik_per_point"])), 4),
                         "gmr_mse_mean": round(float(np.mean(entry["gmr_mse"])), 5),
                         "convergence_warnings": entry["warnings"]}
    own = np.array(totals["rehabgp_time"]["loglik_per_point"])
    same_init = np.array(totals["sklearn_time"]["loglik_per_point"])
    summary["agreement_same_init"] = {"max_abs_loglik_diff": round(float(np.max(np.abs(own - same_init))), 6),
                                      "median_abs_loglik_diff": round(float(np.median(np.abs(own - same_init))), 6)}
    summary["fits"] = cases
    summary["components"] = list(components)
    return summary


def _path_cost(a: np.ndarray, b: np.ndarray, path: np.ndarray) -> float:
    return float(np.linalg.norm(a[path[:, 0]] - b[path[:, 1]], axis=1).sum())


def compare_dtw(seed: int, repeats: int, lengths: tuple[tuple[int, int], ...] = DTW_LENGTHS,
                dims: int = 8) -> list[dict[str, Any]]:
    """Own anti-diagonal numpy DTW against dtaidistance's C DTW (same frames)."""
    from dtaidistance import dtw_ndim

    rng = np.random.default_rng(seed)
    rows = []
    for n, m in lengths:
        # smooth random movements, the second a time-warped, noisy copy of the first
        base = np.cumsum(rng.normal(size=(n, dims)), axis=0) / np.sqrt(n)
        warp = np.sort(rng.uniform(0, n - 1, size=m))
        other = np.array([np.interp(warp, np.arange(n), base[:, d]) for d in range(dims)]).T
        other += rng.normal(scale=0.05, size=other.shape)
        (own_cost, own_path), own_s = _timed(lambda: dtw(base, other), repeats)
        lib_path, lib_s = _timed(lambda: np.array(dtw_ndim.warping_path(base, other, use_c=True)), repeats)
        rows.append({"n": n, "m": m, "dims": dims, "rehabgp_s": round(own_s, 4), "dtaidistance_s": round(lib_s, 4),
                     "speedup": round(own_s / lib_s, 1),
                     "dtaidistance_path_cost_ratio": round(_path_cost(base, other, lib_path) / own_cost, 4)})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", default=None, help="also write the JSON document here")
    parser.add_argument("--quick", action="store_true", help="one case, one component count, two lengths")
    args = parser.parse_args(argv)
    if args.quick:
        gmm_args, dtw_args = dict(components=(4,), max_cases=1), dict(lengths=DTW_LENGTHS[:2])
    else:
        gmm_args, dtw_args = {}, {}
    return emit_json("libraries.py", lambda: {"gmm": compare_gmm(args.seed, args.repeats, **gmm_args),
                                              "dtw": compare_dtw(args.seed, args.repeats, **dtw_args)}, args.json)


if __name__ == "__main__":
    sys.exit(main())

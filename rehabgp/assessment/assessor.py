"""The assessor: frame scores turned into a verdict, the part responsible, its time spans and the error.

Scores are in *calibrated units*. Each part's frame scores (from the strategy) are smoothed over
``smoothing_s`` seconds; each correct demonstration is left out in turn and scored against a
reference refitted without it, which gives each part's left-out repetition scores (its largest
smoothed frame score), from the correct demonstrations alone, no incorrect example.

- ``calibration="parts"`` (the default): each part's *scale* is its own threshold, the
  ``1 - false_alarm / n_parts`` quantile of a log-normal law fitted to that part's left-out scores,
  so that the whole repetition's false-alarm rate is about ``false_alarm``. Scores are divided by
  it, so the threshold is 1 in calibrated units (``scales`` holds each part's threshold in the
  strategy's raw units).
- ``calibration="pooled"``: likewise, with one log standard deviation pooled over the parts
  (``n_parts * (n - 1)`` degrees of freedom from ``n`` demonstrations instead of ``n - 1``).
- ``calibration="overall"``: each part's scale is the median of its left-out scores, and one
  threshold, the ``1 - false_alarm`` quantile of the log-normal law of the repetitions' largest
  calibrated part scores.

The quantile (``bound``): ``"normal"`` (the default), the plug-in normal quantile; ``"student"``, the
Student-t prediction bound of one more repetition (the ``t`` quantile of the spread's degrees of freedom,
times ``sqrt(1 + 1 / n)``: location and spread both estimated from a few demonstrations). At n = 3 on a
part's own two degrees of freedom it is 3.4 standard deviations and puts the threshold above most errors;
on the pooled spread it is usable (``docs/assessment.md``). The log standard deviation is at least
``min_spread`` (a single demonstration, scored against itself, has that spread).

A repetition's part score is its largest calibrated frame score; its score, the largest part score.

A repetition is incorrect exactly when its score exceeds the threshold; the part most
responsible is the part of largest score, or, where an error is recognised, the part of largest
score among those its labelled training example is out of bounds on (``error_parts``: an arm error
that also lifts the spine's score is the arm's). A part is out of bounds where its calibrated score
exceeds the threshold; the segments widen each such run while the score stays above
``span_fraction`` of the run's peak (a quarter: the deviation at half its largest size) and
``span_floor`` times the threshold, runs closer than ``merge_gap_s`` merged
(:func:`~rehabgp.assessment.spans.error_spans`).

Where the strategy offers variants of its reference (``ideal_pose``'s ``spread_window="auto"``: the
demonstrations' spread pooled over the movement or per moment) and training holds labelled incorrect
demonstrations, each variant is calibrated as above and the one kept is the one under which the least
of those examples scores highest over its threshold (``variant``, ``variant_margins``): the choice reads
the labelled errors, the thresholds still only the correct demonstrations.

Error recognition, where training holds labelled incorrect demonstrations: the strategy fits
one reference per error kind (its ideal, as for the correct one). With a strategy that gives pose
residuals (``ideal_pose``), on the out-of-bound parts and frames (above the threshold) the repetition's
deviation from the correct ideal is compared with each kind's template deviation (that kind's
ideal minus the correct one) by their cosine, so that an error a third the size of the labelled
example is still that error; the recognised error is the kind of largest cosine, provided it
reaches ``min_match`` (else ``None``: an error the training data has no example of). With other
strategies, the kind of lowest mean calibrated score there, provided it is lower than the
correct reference's.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from rehabgp.assessment.result import Assessment
from rehabgp.assessment.strategies import ScoreStrategy
from rehabgp.assessment.spans import error_spans, runs, smooth
from rehabgp.errors import ConfigError, DataError

__all__ = ["Assessor", "Assessment", "smooth"]


class Assessor:
    """Calibrates a strategy on an exercise's demonstrations and assesses repetitions.

    :param strategy: the frame scores (:mod:`rehabgp.assessment.strategies`).
    :param false_alarm: the rate of correct repetitions the threshold is set to flag.
    :param smoothing_s: the frame scores' moving-average window, seconds.
    :param merge_gap_s: out-of-bound runs closer than this are one segment.
    :param min_spread: the least standard deviation of the log left-out scores (one demonstration: the one used).
    :param calibration: ``"parts"``: each part's own threshold from its left-out scores, at
        ``false_alarm`` over the number of parts, scores in units of it (the threshold is 1); ``"pooled"``:
        the same with the log-spread pooled over the parts; ``"overall"``: scores in units of each part's
        median left-out score, one threshold on their maximum.
    :param bound: ``"normal"``: the plug-in normal quantile; ``"student"``: the Student-t prediction bound
        of one more repetition.
    :param min_match: the least cosine between a repetition's deviation and an error kind's template
        for the kind to be recognised (strategies with residuals; see :meth:`recognise`).
    :param span_fraction: a segment extends while its part's score stays above this fraction of its peak...
    :param span_floor: ... and above this multiple of the threshold (either at 1: the frames above the
        threshold only).
    """

    def __init__(self, strategy: ScoreStrategy, false_alarm: float = 0.05, smoothing_s: float = 0.5,
                 merge_gap_s: float = 0.3, min_spread: float = 0.15, calibration: str = "parts",
                 min_match: float = 0.5, span_fraction: float = 0.25, span_floor: float = 0.5,
                 bound: str = "normal"):
        if not 0.0 < float(false_alarm) < 0.5:
            raise ConfigError(f"false_alarm must be in (0, 0.5), got {false_alarm!r}")
        for name, value in (("span_fraction", span_fraction), ("span_floor", span_floor)):
            if not 0.0 < float(value) <= 1.0:
                raise ConfigError(f"{name} must be in (0, 1], got {value!r}")
        self.span_fraction, self.span_floor = float(span_fraction), float(span_floor)
        if calibration not in ("parts", "pooled", "overall"):
            raise ConfigError(f"calibration must be 'parts', 'pooled' or 'overall', got {calibration!r}")
        self.calibration = calibration
        if bound not in ("student", "normal"):
            raise ConfigError(f"bound must be 'student' or 'normal', got {bound!r}")
        self.bound = bound
        self.strategy = strategy
        self.false_alarm = float(false_alarm)
        self.smoothing_s = float(smoothing_s)
        self.merge_gap_s = float(merge_gap_s)
        self.min_spread = float(min_spread)
        self.min_match = float(min_match)
        self.exercise = ""
        #: the parts each error kind's labelled examples are out of bounds on (set by :meth:`fit`)
        self.error_parts: dict[str, list[str]] = {}
        self.fps = 30.0

    # ------------------------------------------------------------------ calibration
    def _smoothed(self, scores: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        width = max(1, int(round(self.smoothing_s * self.fps)))
        return {p: smooth(np.asarray(s, dtype=np.float64), width) for p, s in scores.items()}

    def fit(self, trained: Any, demonstrations: Sequence[np.ndarray], exercise: str = "", fps: float = 30.0,
            errors: Mapping[str, Sequence[np.ndarray]] | None = None) -> "Assessor":
        """Learn the references and calibrate on the correct demonstrations (human features, each ``(T_i, D)``).

        :param errors: ``{error kind: [demonstrations]}`` labelled incorrect training examples, if any.
        """
        demos = [np.asarray(d, dtype=np.float64) for d in demonstrations]
        if not demos:
            raise DataError(f"no correct demonstrations of {exercise or 'the exercise'} to assess against")
        self.trained, self.exercise, self.fps = trained, exercise, float(fps)
        self.error_parts = {}  # none while calibrating (a refit does not read the previous fit's)
        reference = self.strategy.fit(trained, demos)
        # one demonstration: scored against itself, the spread floor makes up for it
        held_out = [(self.strategy.fit(trained, [d for j, d in enumerate(demos) if j != i]), demos[i])
                    for i in range(len(demos))] if len(demos) >= 2 else [(reference, demos[0])]
        if len(demos) >= 2:
            self.strategy.share_held_out(trained, reference, held_out)
        kinds = {kind: self.strategy.fit(trained, [np.asarray(d, dtype=np.float64) for d in ds])
                 for kind, ds in (errors or {}).items() if len(ds)}
        examples = [np.asarray(d, dtype=np.float64) for ds in (errors or {}).values() for d in ds]
        variants = tuple(self.strategy.variants())
        #: each variant's margin: its least labelled training error's score over the threshold
        self.variant_margins: dict[str, float] = {}
        if len(variants) > 1 and examples:
            for variant in variants:
                self._calibrate(reference, held_out, kinds, variant)
                self.variant_margins[variant] = min(self.assess(e).score / self.threshold for e in examples)
            # the variant under which training's labelled errors stand out most (the first on a tie)
            self.variant = max(variants, key=lambda v: (self.variant_margins[v], -variants.index(v)))
            if self.variant != variants[-1]:  # the last one calibrated is in place
                self._calibrate(reference, held_out, kinds, self.variant)
        else:
            self.variant = variants[0]
            self._calibrate(reference, held_out, kinds, self.variant)
        found = {kind: [self.assess(np.asarray(d, dtype=np.float64)).body_parts for d in ds]
                 for kind, ds in (errors or {}).items() if len(ds)}
        self.error_parts = {kind: [p for p in self.scales if any(b[p] > self.threshold for b in bs)]
                            for kind, bs in found.items()}
        return self

    def _calibrate(self, reference: Any, held_out: Sequence[tuple[Any, np.ndarray]], kinds: Mapping[str, Any],
                   variant: str | None) -> None:
        """The references of ``variant`` in use, and each part's threshold from the held-out scores."""
        def use(ref: Any) -> Any:
            return self.strategy.with_variant(ref, variant)

        self.reference = use(reference)
        self.error_references = {kind: use(ref) for kind, ref in kinds.items()}
        left_out: list[dict[str, float]] = []
        for ref, demo in held_out:
            s = self._smoothed(self.strategy.frame_scores(use(ref), self.trained, demo))
            left_out.append({p: float(v.max()) for p, v in s.items()})
        parts = list(left_out[0])
        self.left_out_raw = left_out
        if self.calibration in ("parts", "pooled"):
            # each part its own threshold, at false_alarm / parts so that the repetition's rate stays false_alarm
            rate = self.false_alarm / len(parts)
            logs = {p: np.log([max(lo[p], 1e-12) for lo in left_out]) for p in parts}
            pooled = None
            if self.calibration == "pooled" and len(left_out) > 1:  # one log-spread from every part's deviations
                pooled = float(np.sqrt(sum(((v - v.mean()) ** 2).sum() for v in logs.values())
                                       / (len(parts) * (len(left_out) - 1))))
            dof = len(parts) * (len(left_out) - 1)
            self.scales = {p: self._bound(v, rate, pooled, dof) for p, v in logs.items()}
            self.threshold = 1.0
        else:
            self.scales = {p: max(float(np.median([lo[p] for lo in left_out])), 1e-9) for p in parts}
            overall = np.log([max(max(lo[p] / self.scales[p] for p in parts), 1e-12) for lo in left_out])
            self.threshold = self._bound(overall, self.false_alarm)
        self.left_out = [max(lo[p] / self.scales[p] for p in parts) for lo in left_out]

    def _bound(self, logs: np.ndarray, rate: float, spread: float | None = None, dof: int | None = None) -> float:
        """The ``1 - rate`` bound of one more left-out score from the log scores ``logs`` (of one part, or all).

        :param spread: the log-spread to use (default: that of ``logs``, with ``logs.size - 1`` degrees of freedom).
        :param dof: the degrees of freedom of ``spread`` (the Student-t bound's).
        """
        from scipy import stats

        if spread is None:
            spread, dof = (float(logs.std(ddof=1)), logs.size - 1) if logs.size > 1 else (0.0, 0)
        spread = max(spread, self.min_spread)
        if self.bound == "student" and dof:
            # a prediction bound: the location and the spread are both estimated from a few demonstrations
            return float(np.exp(logs.mean() + stats.t.ppf(1.0 - rate, dof) * spread * np.sqrt(1 + 1 / logs.size)))
        return float(np.exp(logs.mean() + stats.norm.ppf(1.0 - rate) * spread))

    @property
    def part_thresholds(self) -> dict[str, float]:
        """Each part's threshold in the strategy's raw units (``scales`` times ``threshold``)."""
        return {p: float(v * self.threshold) for p, v in self.scales.items()}

    # ------------------------------------------------------------------ assessment
    def calibrated(self, reference: Any, features: np.ndarray, role: str | None) -> dict[str, np.ndarray]:
        """``{part: (T,)}`` smoothed frame scores against a reference, in calibrated units."""
        raw = self._smoothed(self.strategy.frame_scores(reference, self.trained, features, role))
        return {p: v / self.scales[p] for p, v in raw.items()}

    def assess(self, features: np.ndarray, role: str | None = None, name: str = "",
               frames: np.ndarray | None = None) -> Assessment:
        """Assess one repetition (human features ``(T, D)``, read through back constraint ``role``).

        :param frames: each row's frame in the recording's file (:meth:`Recording.source_frames
            <rehabgp.data.recording.Recording.source_frames>`), increasing: the segments' times are then on the
            file's clock where the loader dropped frames. ``None``: row ``t`` is frame ``t``.
        """
        if not hasattr(self, "reference"):
            raise ConfigError("the assessor is not fitted: call fit() first")
        features = np.asarray(features, dtype=np.float64)
        index = np.arange(features.shape[0]) if frames is None else np.asarray(frames, dtype=np.int64)
        if index.shape != (features.shape[0],) or (index.size > 1 and np.any(np.diff(index) <= 0)):
            raise DataError(f"frames must be {features.shape[0]} increasing frame indices, one per feature row")
        identity = index.size == 0 or (index[0] == 0 and index[-1] == index.size - 1)
        scores = self.calibrated(self.reference, features, role)
        body_parts = {p: float(v.max()) for p, v in scores.items()}
        score = max(body_parts.values())
        flagged = score > self.threshold
        part = max(body_parts, key=body_parts.get) if flagged else None
        gap = int(round(self.merge_gap_s * self.fps))

        def spans(rule: Any) -> list[tuple[str, int, int]]:
            return [(p, a, b) for p, v in scores.items() for a, b in rule(v)]

        def segments(found: list[tuple[str, int, int]]) -> list[dict[str, Any]]:
            out = [{"start_s": round(float(index[a]) / self.fps, 4), "end_s": round(float(index[b] + 1) / self.fps, 4),
                    "body_part": p} for p, a, b in found]
            return sorted(out, key=lambda s: (s["start_s"], s["body_part"]))

        out_of_bounds = spans(lambda v: runs(v > self.threshold, gap))
        result = Assessment(self.exercise, self.fps, score, self.threshold, body_parts, part, None,
                            segments(out_of_bounds), scores, input=name, part_thresholds=self.part_thresholds,
                            frames=None if identity else index)
        if flagged and self.error_references:  # on the frames above the threshold
            result.error = self._recognise(features, _masks(out_of_bounds, features.shape[0]), scores, role)
            among = self.error_parts.get(result.error or "")
            if among and part not in among:
                result.body_part = part = max(among, key=body_parts.get)
        result.segments = segments(spans(lambda v: error_spans(v, self.threshold, gap, self.span_fraction,
                                                               self.span_floor)))
        result.worst_frame = int(np.argmax(scores[part] if part else
                                           np.max(np.stack(list(scores.values())), axis=0)))
        return result

    def recognise(self, features: np.ndarray, result: Assessment, role: str | None = None) -> str | None:
        """The error kind whose reference is closest on the out-of-bound parts and frames.

        ``None`` where the correct reference is closer there (a kind training has no example of).
        """
        index = np.arange(features.shape[0]) if result.frames is None else np.asarray(result.frames)
        found = []
        for s in result.segments:  # the segment's rows: those whose file frame lies inside it
            a, b = np.searchsorted(index, [round(s["start_s"] * self.fps), round(s["end_s"] * self.fps)])
            if b > a:
                found.append((s["body_part"], int(a), int(b) - 1))
        return self._recognise(features, _masks(found, features.shape[0]), result.frame_scores, role)

    def _recognise(self, features: np.ndarray, masks: dict[str, np.ndarray], frame_scores: Mapping[str, np.ndarray],
                   role: str | None) -> str | None:
        """:meth:`recognise` on the rows ``masks`` marks per part (every row of every part where none is marked)."""
        T = features.shape[0]
        if not masks:
            masks = {p: np.ones(T, dtype=bool) for p in frame_scores}

        if hasattr(self.strategy, "residuals"):
            return self._nearest_template(features, masks, role)

        def distance(scores: Mapping[str, np.ndarray]) -> float:
            return float(np.mean(np.concatenate([scores[p][m] for p, m in masks.items()])))

        correct = distance(frame_scores)
        kinds = {k: distance(self.calibrated(ref, features, role)) for k, ref in self.error_references.items()}
        best = min(kinds, key=kinds.get)
        return best if kinds[best] < correct else None

    def _nearest_template(self, features: np.ndarray, masks: Mapping[str, np.ndarray], role: str | None) -> str | None:
        """The kind whose deviation from the ideal points the way the repetition's does, whatever its size.

        On the out-of-bound parts and frames, the repetition's residual from the correct ideal ``z``
        and each kind's template deviation ``d`` (its ideal pose minus the correct one, both at their
        matched times; whitened by the correct reference's variance) are compared by their cosine: a
        small error is a fraction of its kind's deviation. ``None`` under ``min_match``.
        """
        own = self.strategy.residuals(self.reference, self.trained, features, role)
        cosines = {}
        for kind, ref in self.error_references.items():
            theirs = self.strategy.residuals(ref, self.trained, features, role)
            zz = zd = dd = 0.0
            for p, m in masks.items():
                r, var, _ = own[p]
                z, d = r[m] / np.sqrt(var[m]), (r[m] - theirs[p][0][m]) / np.sqrt(var[m])
                zz, zd, dd = zz + float((z * z).sum()), zd + float((z * d).sum()), dd + float((d * d).sum())
            cosines[kind] = zd / np.sqrt(zz * dd) if zz > 0 and dd > 0 else 0.0
        best = max(cosines, key=cosines.get)
        return best if cosines[best] >= self.min_match else None


def _masks(spans: Sequence[tuple[str, int, int]], n_rows: int) -> dict[str, np.ndarray]:
    """``{part: (n_rows,) bool}``: the rows inside the ``(part, first, last)`` spans."""
    out: dict[str, np.ndarray] = {}
    for part, a, b in spans:
        out.setdefault(part, np.zeros(n_rows, dtype=bool))[a:b + 1] = True
    return out

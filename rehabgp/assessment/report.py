"""What an assessment writes: the JSON report, a KERAAL Anvil annotation, the figure, the summary and the HTML page."""
from __future__ import annotations

import base64
import csv
import html
import io
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from rehabgp.assessment.result import Assessment
from rehabgp.data.anvil import AnvilAnnotation, AnvilElement

__all__ = ["to_anvil", "from_anvil", "figure", "summary_columns", "summary_rows", "write_summary", "html_page",
           "SUMMARY_COLUMNS"]

SUMMARY_COLUMNS = ["input", "label", "score", "threshold", "body_part", "error", "start_s", "end_s"]
EVALUATION_TRACK, ERROR_TRACK = "Global evaluation", "Global error"


def to_anvil(result: Assessment, duration_s: float, video: str | None = None) -> AnvilAnnotation:
    """The assessment as the doctors' Anvil tracks.

    ``Global evaluation``: one element over the recording (``evaluation``: Correct or Incorrect);
    ``Global error``: one element per segment (``type``: the recognised error or ``unknown``,
    ``bodyPart``: the segment's part), or one ``type="none"`` element when correct. The head's
    info records the score, the threshold and the part most responsible.
    """
    evaluation = "Incorrect" if result.label == "incorrect" else "Correct"
    elements = [AnvilElement(EVALUATION_TRACK, 0, 0.0, float(duration_s), {"evaluation": evaluation})]
    if result.label == "incorrect" and result.segments:
        for k, s in enumerate(result.segments):
            elements.append(AnvilElement(ERROR_TRACK, k, float(s["start_s"]), float(s["end_s"]),
                                         {"type": result.error or "unknown", "bodyPart": s["body_part"]}))
    else:
        elements.append(AnvilElement(ERROR_TRACK, 0, 0.0, float(duration_s), {"type": "none"}))
    errors = [e.attributes["type"] for e in elements if e.track == ERROR_TRACK and e.attributes["type"] != "none"]
    parts = [e.attributes["bodyPart"] for e in elements if "bodyPart" in e.attributes]
    info = {"score": repr(float(result.score)), "threshold": repr(float(result.threshold)),
            "body_part": result.body_part or "none", "exercise": result.exercise,
            **{f"threshold_{p}": repr(float(v)) for p, v in result.part_thresholds.items()}}
    return AnvilAnnotation(evaluation=evaluation, errors=errors, body_parts=parts, severities=[], elements=elements,
                           tracks={EVALUATION_TRACK: "primary", ERROR_TRACK: "primary"}, video=video, info=info)


def from_anvil(annotation: AnvilAnnotation) -> dict[str, Any]:
    """The report's keys an annotation gives (a doctor's or :func:`to_anvil`'s).

    ``label`` from the global evaluation; ``error`` the first error type (``unknown`` read as
    ``None``); ``segments`` the error track's spans with their ``bodyPart``; ``body_part`` the head's
    (:func:`to_anvil`) or else the first error's.
    """
    correct = annotation.correct
    label = None if correct is None else ("correct" if correct else "incorrect")
    error = annotation.errors[0] if annotation.errors else None
    segments = []
    for e in annotation.elements:
        kind = {k.lower(): v for k, v in e.attributes.items()}.get("type", "")
        if "error" in e.track.lower() and kind.strip().lower() not in ("none", ""):
            part = {k.lower(): v for k, v in e.attributes.items()}.get("bodypart")
            segments.append({"start_s": e.start, "end_s": e.end, "body_part": part})
    part = annotation.info.get("body_part")
    part = (None if part == "none" else part) if part is not None else \
        (annotation.body_parts[0] if annotation.body_parts else None)
    out: dict[str, Any] = {"label": label, "error": None if error == "unknown" else error, "body_part": part,
                           "segments": segments}
    for key in ("score", "threshold"):
        if key in annotation.info:
            out[key] = float(annotation.info[key])
    raw = {k[len("threshold_"):]: float(v) for k, v in annotation.info.items() if k.startswith("threshold_")}
    if raw:
        out["part_thresholds"] = raw
    return out


def figure(result: Assessment, recording: Any = None, ideal: np.ndarray | None = None, space: Any = None) -> Any:
    """Each part's score over time with the threshold and the flagged spans shaded; the pose at the worst frame.

    :param recording: the repetition (:class:`~rehabgp.data.recording.Recording`) or ``None``.
    :param ideal: the ideal pose's human features matched with the worst frame, if known.
    :param space: the human space (decodes features into a skeleton).
    :return: a matplotlib figure.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rehabgp.plots.poses import draw_skeleton

    pose = space is not None and recording is not None
    fig, axes = plt.subplots(1, 2 if pose else 1, figsize=(11 if pose else 8, 3.8),
                             gridspec_kw={"width_ratios": [3, 1]} if pose else None, squeeze=False)
    ax = axes[0, 0]
    colours = dict(zip(result.frame_scores, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    for part, values in result.frame_scores.items():
        t = result.times
        ax.plot(t, values, color=colours[part], label=part)
    for s in result.segments:
        ax.axvspan(s["start_s"], s["end_s"], color=colours.get(s["body_part"], "grey"), alpha=0.18)
    ax.axhline(result.threshold, color="black", linestyle="--", linewidth=1, label="threshold")
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("score (calibrated)")
    verdict = result.label + (f", {result.body_part}" if result.body_part else "") + \
        (f", {result.error}" if result.error else "")
    ax.set_title(f"{Path(result.input).name or result.exercise}: {verdict} (score {result.score:.2f}, "
                 f"threshold {result.threshold:.2f})", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    if pose:
        pax = axes[0, 1]
        frame = int(result.worst_frame)
        features = space.encode(recording)
        body = space.decode(features[frame:frame + 1])
        draw_skeleton(pax, body.frames[0], body.names, colour="tab:red")
        if ideal is not None:
            ref = space.decode(np.asarray(ideal)[None])
            draw_skeleton(pax, ref.frames[0], ref.names, colour="tab:blue")
        pax.set_title(f"t = {result.times[frame]:.2f} s: repetition (red), ideal (blue)", fontsize=8)
    fig.tight_layout()
    return fig


def summary_columns(results: Sequence[Assessment]) -> list[str]:
    """:data:`SUMMARY_COLUMNS`, then ``threshold_<part>`` per body part: its threshold in raw score units."""
    parts = list(dict.fromkeys(p for r in results for p in r.part_thresholds))
    return SUMMARY_COLUMNS + [f"threshold_{p}" for p in parts]


def summary_rows(results: Sequence[Assessment]) -> list[dict[str, Any]]:
    """One row per assessment: :func:`summary_columns` (the span of the responsible part's segments)."""
    rows = []
    for r in results:
        spans = [s for s in r.segments if s["body_part"] == r.body_part]
        rows.append({"input": r.input, "label": r.label, "score": round(float(r.score), 4),
                     "threshold": round(float(r.threshold), 4), "body_part": r.body_part or "",
                     "error": r.error or "", "start_s": min(s["start_s"] for s in spans) if spans else "",
                     "end_s": max(s["end_s"] for s in spans) if spans else "",
                **{f"threshold_{p}": round(float(v), 6) for p, v in r.part_thresholds.items()}})
    return rows


def write_summary(results: Sequence[Assessment], path: str | os.PathLike) -> None:
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=summary_columns(results), restval="")
        writer.writeheader()
        writer.writerows(summary_rows(results))


def png_bytes(fig: Any, dpi: int = 90) -> bytes:
    """A figure as PNG bytes (so that it can be closed at once and a long batch holds no open figure)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def _png(fig: Any) -> str:
    return base64.b64encode(fig if isinstance(fig, bytes) else png_bytes(fig, dpi=80)).decode("ascii")


def html_page(results: Sequence[Assessment], figures: Sequence[Any], title: str = "Movement assessment") -> str:
    """One self-contained page: the summary table, then each repetition's verdict and figure (inline PNG).

    :param figures: per result, a matplotlib figure, its PNG bytes (:func:`png_bytes`) or ``None``.
    """
    esc = html.escape
    rows, columns = summary_rows(results), summary_columns(results)
    head = "".join(f"<th>{esc(c)}</th>" for c in columns)
    body = "".join("<tr class='{}'>{}</tr>".format(r["label"], "".join(f"<td>{esc(str(r.get(c, '')))}</td>"
                                                                        for c in columns)) for r in rows)
    sections = []
    for k, (r, fig) in enumerate(zip(results, figures)):
        verdict = esc(r.label) + (f" &mdash; {esc(r.body_part)}" if r.body_part else "") + \
            (f", {esc(r.error)}" if r.error else "")
        spans = ", ".join(f"{s['start_s']:.2f}-{s['end_s']:.2f} s ({esc(s['body_part'])})" for s in r.segments)
        img = f"<img alt='scores of {esc(Path(r.input).name)}' src='data:image/png;base64,{_png(fig)}'>" \
            if fig is not None else ""
        sections.append(f"<section id='rep{k}'><h2>{esc(Path(r.input).name)}: {verdict}</h2>"
                        f"<p>score {r.score:.2f}, threshold {r.threshold:.2f}; out of bounds: {spans or 'none'}</p>"
                        f"{img}</section>")
    style = ("body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #999;"
             "padding:3px 8px}tr.incorrect{background:#fde0dc}img{max-width:100%}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{esc(title)}</title><style>{style}</style>"
            f"</head><body><h1>{esc(title)}</h1><table id='summary'><thead><tr>{head}</tr></thead><tbody>{body}"
            f"</tbody></table>{''.join(sections)}</body></html>\n")


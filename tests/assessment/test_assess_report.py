"""What an assessment writes: Anvil (round trip through rehabgp's reader), figure, summary, HTML page."""
from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import pytest

from rehabgp.assessment import Assessment
from rehabgp.assessment.report import SUMMARY_COLUMNS, figure, from_anvil, html_page, to_anvil, write_summary
from rehabgp.data.anvil import load_anvil, save_anvil

KERAAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "keraal"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _result(label: str = "incorrect") -> Assessment:
    import numpy as np

    scores = {"left_arm": np.linspace(0.2, 9.0, 60), "right_arm": np.full(60, 0.5), "spine": np.full(60, 0.4)}
    segments = [{"start_s": 1.2, "end_s": 2.0, "body_part": "left_arm"}] if label == "incorrect" else []
    score = 9.0 if label == "incorrect" else 0.6
    return Assessment("CTK", 30.0, score, 3.0, {p: float(v.max()) for p, v in scores.items()},
                      "left_arm" if label == "incorrect" else None, "arms_not_raised" if label == "incorrect"
                      else None, segments, scores if label == "incorrect" else {p: v * 0 + 0.5 for p, v in
                                                                                 scores.items()},
                      input=f"/data/{label}.txt", worst_frame=59,
                      part_thresholds={"left_arm": 6.0, "right_arm": 1.5, "spine": 0.9})


@pytest.mark.parametrize("label", ["incorrect", "correct"])
def test_anvil_round_trip(tmp_path, label):
    result = _result(label)
    annotation = to_anvil(result, duration_s=2.0, video="rec.avi")
    path = tmp_path / "rec.anvil"
    save_anvil(annotation, path)
    back = load_anvil(path)
    assert back.elements == annotation.elements and back.tracks == annotation.tracks
    assert (back.evaluation, back.errors, back.body_parts, back.video, back.info) == \
        (annotation.evaluation, annotation.errors, annotation.body_parts, annotation.video, annotation.info)
    parsed = from_anvil(back)
    report = result.to_dict()
    keys = ("label", "error", "body_part", "segments", "score", "threshold", "part_thresholds")
    assert {k: parsed[k] for k in keys} == {k: report[k] for k in keys}
    with pytest.raises(Exception, match="exists"):
        save_anvil(annotation, path)


def test_doctors_annotations_in_the_report_format():
    files = sorted(KERAAL.glob("group*/annotator*/*.anvil")) if KERAAL.is_dir() else []
    if not files:
        pytest.skip(f"KERAAL annotations not found under {KERAAL.resolve()} (shared, read-only data)")
    parsed = {f.name: from_anvil(load_anvil(f)) for f in files}
    wrong = parsed["G1A-CTK-R1-Brest-022.anvil"]
    assert wrong == {"label": "incorrect", "error": "Error1", "body_part": "BothArms",
                     "segments": [{"start_s": 0.0, "end_s": 20.0, "body_part": "BothArms"}]}
    right = parsed["G2A-CTK-S1-Brest-029.anvil"]
    assert right["label"] == "correct" and right["error"] is None and right["segments"] == []


def test_summary_and_page(tmp_path):
    results = [_result("incorrect"), _result("correct")]
    write_summary(results, tmp_path / "summary.csv")
    rows = list(csv.DictReader(open(tmp_path / "summary.csv", encoding="utf-8")))
    assert list(rows[0]) == SUMMARY_COLUMNS + ["threshold_left_arm", "threshold_right_arm", "threshold_spine"]
    assert float(rows[0]["threshold_left_arm"]) == 6.0 and float(rows[1]["threshold_spine"]) == 0.9
    assert rows[0]["label"] == "incorrect" and rows[0]["body_part"] == "left_arm" and float(rows[0]["start_s"]) == 1.2
    assert rows[1]["label"] == "correct" and rows[1]["start_s"] == ""
    figs = [figure(r) for r in results]
    page = html_page(results, figs)
    assert "<th>threshold_left_arm</th>" in page
    assert page.count("<section") == 2 and page.count("data:image/png;base64,") == 2 and "<script" not in page


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium not installed (Debian: apt-get install chromium)")
def test_page_renders_in_headless_chromium(tmp_path):
    results = [_result("incorrect"), _result("correct")]
    page = tmp_path / "report.html"
    page.write_text(html_page(results, [figure(r) for r in results]), encoding="utf-8")
    proc = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--dump-dom", page.as_uri()],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    dom = proc.stdout
    assert dom.count("<tr class=\"incorrect\">") == 1 and dom.count("<tr class=\"correct\">") == 1
    assert dom.count("<img") == 2 and "left_arm" in dom
    shot = tmp_path / "shot.png"
    subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", f"--screenshot={shot}",
                    "--window-size=1000,1400", page.as_uri()], capture_output=True, timeout=120, check=True)
    assert shot.stat().st_size > 10_000  # the figures are drawn, not broken-image placeholders

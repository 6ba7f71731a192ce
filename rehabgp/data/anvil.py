"""Anvil XML annotations of the KERAAL videos (``group*/annotator*/*.anvil``).

The doctors' annotations have ``<annotation><head>`` (specification and video
sources) and ``<body>`` with ``<track name=... type=...>`` elements holding
``<el index start end>`` elements (times in seconds) with ``<attribute name>``
children. The KERAAL tracks are ``Global evaluation`` (``evaluation``: Correct or
Incorrect) and ``Global error`` (``type``: Error1.. or ``none``, ``bodyPart``,
``Evaluation``: e.g. SmallError). The files may be UTF-8 or UTF-16 (with or
without a BOM, whatever the XML declaration says: the samples declare UTF-8 and
note ``encoding UTF-16`` in their head); the encoding is detected from the bytes.
"""
from __future__ import annotations

import codecs
import math
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Any

from rehabgp.data._common import read_bytes
from rehabgp.data.filenames import parse_keraal_name
from rehabgp.errors import DataError

__all__ = ["AnvilElement", "AnvilAnnotation", "load_anvil", "parse_anvil", "anvil_text", "save_anvil"]

_DECLARATION = re.compile(r"^\s*<\?xml[^>]*\?>", re.DOTALL)
_NO_ERROR = {"none", "", "no", "noerror", "correct"}


@dataclass
class AnvilElement:
    """One annotated time span of a track.

    :param track: the track's name.
    :param index: the element's index in its track.
    :param start: start time in seconds.
    :param end: end time in seconds.
    :param attributes: ``{attribute name: text}``.
    """

    track: str
    index: int | None
    start: float
    end: float
    attributes: dict[str, str] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass
class AnvilAnnotation:
    """An Anvil annotation file.

    :param evaluation: the global evaluation (``"Correct"``, ``"Incorrect"``) or ``None``.
    :param errors: error labels of the ``Global error`` track (``"Error1"``...; ``none`` left out).
    :param body_parts: body parts the errors concern (``"BothArms"``...).
    :param severities: the errors' ``Evaluation`` values (``"SmallError"``...).
    :param elements: every time span of every track, in file order.
    :param tracks: ``{track name: track type}``.
    :param video: the annotated video's path as the file states it.
    :param specification: the Anvil specification's path.
    :param info: the head's ``<info key=...>`` values.
    :param metadata: source file and the fields its name gives.
    """

    evaluation: str | None
    errors: list[str]
    body_parts: list[str]
    severities: list[str]
    elements: list[AnvilElement]
    tracks: dict[str, str]
    video: str | None = None
    specification: str | None = None
    info: dict[str, str] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def correct(self) -> bool | None:
        """``True``/``False`` from the global evaluation, ``None`` if there is none."""
        if self.evaluation is None:
            return None
        return self.evaluation.strip().lower() == "correct"

    def spans(self, track: str) -> list[tuple[float, float]]:
        """``(start, end)`` seconds of a track's elements."""
        return [(e.start, e.end) for e in self.elements if e.track == track]


def _decode(data: bytes, path: Any) -> str:
    if not data.strip():
        raise DataError("empty file: expected an Anvil XML annotation", path)
    for bom, enc in ((codecs.BOM_UTF8, "utf-8"), (codecs.BOM_UTF32_LE, "utf-32-le"),
                     (codecs.BOM_UTF32_BE, "utf-32-be"), (codecs.BOM_UTF16_LE, "utf-16-le"),
                     (codecs.BOM_UTF16_BE, "utf-16-be")):
        if data.startswith(bom):
            data, encoding = data[len(bom):], enc
            break
    else:
        if len(data) >= 2 and data[0] == 0 and data[1] != 0:
            encoding = "utf-16-be"
        elif len(data) >= 2 and data[0] != 0 and data[1] == 0:
            encoding = "utf-16-le"
        else:
            encoding = "utf-8"
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise DataError(f"expected {encoding} text (an Anvil XML annotation), found undecodable bytes at "
                        f"offset {exc.start}", path) from None


def _seconds(value: str | None, path: Any, where: str) -> float:
    try:
        out = float(value) if value is not None else math.nan
    except ValueError:
        out = math.nan
    if not math.isfinite(out):
        raise DataError(f"expected a time in seconds, got {value!r}", path, where)
    return out


def parse_anvil(text: str, path: str | os.PathLike | None = None) -> AnvilAnnotation:
    """An :class:`AnvilAnnotation` from the XML text (see :func:`load_anvil`)."""
    body_text = _DECLARATION.sub("", text, count=1)
    try:
        root = ET.fromstring(body_text)
    except ET.ParseError as exc:
        line, col = exc.position
        raise DataError(f"malformed XML: {exc}", path,
                        f"line {line}") from None
    if root.tag != "annotation":
        raise DataError(f"expected an Anvil <annotation> root element, got <{root.tag}>", path, root.tag)
    head = root.find("head")
    body = root.find("body")
    if body is None:
        raise DataError("expected a <body> element in <annotation>", path, "body")
    video = specification = None
    info: dict[str, str] = {}
    if head is not None:
        for child in head:
            if child.tag == "video" and video is None:
                video = child.get("src")
            elif child.tag == "specification":
                specification = child.get("src")
            elif child.tag == "info" and child.get("key"):
                info[child.get("key", "")] = (child.text or "").strip()
    elements: list[AnvilElement] = []
    tracks: dict[str, str] = {}
    for t, track in enumerate(body.iter("track")):
        name = track.get("name")
        if not name:
            raise DataError("expected a name attribute on every <track>", path, f"track {t + 1}")
        tracks[name] = track.get("type", "")
        for e, el in enumerate(track.findall("el")):
            where = f"track {name!r}, el {e + 1}"
            start = _seconds(el.get("start"), path, where + " start")
            end = _seconds(el.get("end"), path, where + " end")
            if end < start:
                raise DataError(f"element ends ({end:g} s) before it starts ({start:g} s)", path, where)
            index = el.get("index")
            attributes = {a.get("name", ""): (a.text or "").strip() for a in el.findall("attribute")}
            elements.append(AnvilElement(track=name, index=int(index) if index and index.isdigit() else None,
                                         start=start, end=end, attributes=attributes))
    evaluation = None
    errors: list[str] = []
    parts: list[str] = []
    severities: list[str] = []
    for el in elements:
        low = {k.lower(): v for k, v in el.attributes.items()}
        track = el.track.lower()
        if "evaluation" in track and evaluation is None:
            evaluation = el.attributes.get("evaluation") or low.get("evaluation")
        if "error" in track:
            kind = low.get("type")
            if kind is not None and kind.strip().lower() not in _NO_ERROR:
                errors.append(kind)
                if low.get("bodypart"):
                    parts.append(low["bodypart"])
                if low.get("evaluation"):
                    severities.append(low["evaluation"])
    metadata: dict[str, Any] = {"source": None if path is None else str(path)}
    if path is not None:
        fields = parse_keraal_name(path)
        metadata.update({k: fields[k] for k in ("group", "exercise", "participant", "site", "recording")
                         if fields.get(k) is not None})
    return AnvilAnnotation(evaluation=evaluation, errors=errors, body_parts=parts, severities=severities,
                           elements=elements, tracks=tracks, video=video, specification=specification,
                           info=info, metadata=metadata)


def load_anvil(path: str | os.PathLike) -> AnvilAnnotation:
    """Load an Anvil annotation file (UTF-8 or UTF-16, BOM or not).

    :raises DataError: undecodable bytes, malformed XML (its line named), no ``<annotation>``
        root or ``<body>``, a non-numeric or reversed time span.
    """
    return parse_anvil(_decode(read_bytes(path), path), path)


#: characters XML 1.0 cannot hold, even escaped (control characters but tab, line feed and carriage return)
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def _xml(value: Any) -> str | None:
    """``value`` as text an XML file can hold: a character XML 1.0 forbids becomes U+FFFD (a file name holding an
    escape character would otherwise make a file no XML reader accepts)."""
    return None if value is None else _NOT_XML.sub("\ufffd", str(value))


def anvil_text(annotation: AnvilAnnotation) -> str:
    """The Anvil XML text of an annotation (UTF-8): its head (video, specification, info) and tracks.

    Tracks are written in the order of ``annotation.tracks`` (then any track only its elements
    name), each element with its index, start and end (seconds) and attributes, so that
    :func:`parse_anvil` reads the same annotation back.
    """
    root = ET.Element("annotation")
    head = ET.SubElement(root, "head")
    if annotation.specification is not None:
        ET.SubElement(head, "specification", src=_xml(annotation.specification))
    if annotation.video is not None:
        ET.SubElement(head, "video", src=_xml(annotation.video))
    for key, value in annotation.info.items():
        ET.SubElement(head, "info", key=_xml(key)).text = _xml(value)
    body = ET.SubElement(root, "body")
    names = list(annotation.tracks) + [e.track for e in annotation.elements if e.track not in annotation.tracks]
    for name in dict.fromkeys(names):
        track = ET.SubElement(body, "track", name=_xml(name), type=_xml(annotation.tracks.get(name, "primary")))
        for k, e in enumerate(el for el in annotation.elements if el.track == name):
            node = ET.SubElement(track, "el", index=str(e.index if e.index is not None else k),
                                 start=repr(float(e.start)), end=repr(float(e.end)))
            for attr, value in e.attributes.items():
                ET.SubElement(node, "attribute", name=_xml(attr)).text = _xml(value)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def save_anvil(annotation: AnvilAnnotation, path: str | os.PathLike, overwrite: bool = False) -> None:
    """Write an annotation as an Anvil file (atomically; an existing file only with ``overwrite``)."""
    from rehabgp.io import atomic_write_text

    atomic_write_text(path, anvil_text(annotation), overwrite=overwrite)

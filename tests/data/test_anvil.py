"""Anvil annotations: the two samples, UTF-16 with and without a BOM, malformed XML, random bytes."""
from __future__ import annotations

import codecs

import pytest
from hypothesis import given, settings, strategies as st

from rehabgp.data.anvil import AnvilAnnotation, load_anvil
from rehabgp.errors import DataError

from .conftest import KERAAL, need, write_file

G1A = KERAAL / "group1A" / "annotator" / "G1A-CTK-R1-Brest-022.anvil"
G2A = KERAAL / "group2A" / "annotator" / "G2A-CTK-S1-Brest-029.anvil"

TEXT = """<?xml version="1.0" encoding="UTF-8"?>
<annotation>
  <head><video src="Vid001.avi" master="true" /></head>
  <body>
    <track name="Global evaluation" type="primary">
      <el index="0" start="0" end="12.5"><attribute name="evaluation">Incorrect</attribute></el>
    </track>
    <track name="Global error" type="primary">
      <el index="0" start="1.5" end="4"><attribute name="type">Error2</attribute>
        <attribute name="bodyPart">LeftArm</attribute><attribute name="Evaluation">BigError</attribute></el>
      <el index="1" start="6" end="9.25"><attribute name="type">Error3</attribute></el>
    </track>
  </body>
</annotation>
"""


def test_incorrect_sample(keraal):
    ann = load_anvil(need(G1A))
    assert isinstance(ann, AnvilAnnotation)
    assert ann.evaluation == "Incorrect" and ann.correct is False
    assert ann.errors == ["Error1"] and ann.body_parts == ["BothArms"] and ann.severities == ["SmallError"]
    assert ann.spans("Global evaluation") == [(0.0, 20.0)] and ann.spans("Global error") == [(0.0, 20.0)]
    assert ann.tracks == {"Global evaluation": "primary", "Global error": "primary"}
    assert ann.video.endswith("Vid022.avi") and ann.info["encoding"] == "UTF-16"
    assert ann.metadata["group"] == "G1A" and ann.metadata["recording"] == "022"


def test_correct_sample(keraal):
    ann = load_anvil(need(G2A))
    assert ann.evaluation == "Correct" and ann.correct is True
    assert ann.errors == [] and ann.body_parts == []
    assert ann.spans("Global error") == [(0.0, 19.2)]


@pytest.mark.parametrize("encoding, bom", [("utf-8", b""), ("utf-8", codecs.BOM_UTF8),
                                           ("utf-16-le", codecs.BOM_UTF16_LE), ("utf-16-be", codecs.BOM_UTF16_BE),
                                           ("utf-16-le", b""), ("utf-16-be", b"")])
def test_encodings_are_detected(tmp_path, encoding, bom):
    ann = load_anvil(write_file(tmp_path, "a.anvil", bom + TEXT.encode(encoding)))
    assert ann.evaluation == "Incorrect" and ann.errors == ["Error2", "Error3"]
    assert ann.body_parts == ["LeftArm"] and ann.severities == ["BigError"]
    assert ann.spans("Global error") == [(1.5, 4.0), (6.0, 9.25)]
    assert ann.elements[1].attributes["bodyPart"] == "LeftArm" and ann.elements[2].duration == 3.25


def test_a_utf16_copy_of_a_sample(keraal, tmp_path):
    data = need(G1A).read_bytes()
    ann = load_anvil(write_file(tmp_path, "G1A-CTK-R1-Brest-022.anvil",
                                codecs.BOM_UTF16_LE + data.decode("utf-8").encode("utf-16-le")))
    assert ann.errors == ["Error1"] and ann.metadata["participant"] == "R1"


@pytest.mark.parametrize("text, message", [
    ("<annotation><body><track name='x'></body></annotation>", "malformed XML"),
    ("<annotation>\n<body>\n<track name='x'>\n<el start='a' end='1'/></track></body></annotation>", "start"),
    ("<annotation><body><track name='x'><el start='3' end='1'/></track></body></annotation>", "before it starts"),
    ("<annotation><head/></annotation>", "<body>"),
    ("<html><body/></html>", "<annotation>"),
    ("<annotation><body><track><el start='0' end='1'/></track></body></annotation>", "name attribute"),
    ("", "empty file"),
])
def test_malformed_files(tmp_path, text, message):
    path = write_file(tmp_path, "bad.anvil", text)
    with pytest.raises(DataError, match=message) as info:
        load_anvil(path)
    assert str(path) in str(info.value)


def test_malformed_xml_names_the_line(tmp_path):
    path = write_file(tmp_path, "bad.anvil", TEXT.replace("</track>\n    <track", "</trak>\n    <track", 1))
    with pytest.raises(DataError) as info:
        load_anvil(path)
    assert info.value.where == "line 7"


def _loads_or_data_error(path):
    try:
        load_anvil(path)
    except DataError:
        pass


@settings(max_examples=50, deadline=None)
@given(st.binary(max_size=500))
def test_random_bytes(scratch, data):
    _loads_or_data_error(write_file(scratch, "r.anvil", data))


@settings(max_examples=50, deadline=None)
@given(st.integers(0, len(TEXT)), st.sampled_from(["utf-8", "utf-16"]))
def test_truncated_prefixes(scratch, cut, encoding):
    _loads_or_data_error(write_file(scratch, "p.anvil", TEXT[:cut].encode(encoding)))


def test_characters_xml_cannot_hold_are_replaced_not_written():
    """A recording name holding a control character (an escape in a file name) still gives a file the reader
    reads back: the character becomes U+FFFD, everything else is kept."""
    from rehabgp.data.anvil import AnvilAnnotation, AnvilElement, anvil_text, parse_anvil

    ann = AnvilAnnotation("Incorrect", ["Error1"], ["LeftArm"], [],
                          [AnvilElement("Global error", 0, 0.5, 1.5, {"type": "Error1", "note": "a\x07b"})],
                          {"Global error": "primary"}, video="rec\x1b\udcff.txt", info={"k\x01": "v"})
    back = parse_anvil(anvil_text(ann))  # \udcff: what Python makes of a file name's undecodable byte
    assert back.video == "rec\ufffd\ufffd.txt" and back.info == {"k\ufffd": "v"}
    anvil_text(ann).encode("utf-8")  # the file's text encodes
    assert back.elements[0].attributes == {"type": "Error1", "note": "a\ufffdb"}
    assert (back.elements[0].start, back.elements[0].end) == (0.5, 1.5)

"""The C frame path against pymavlink: random and mutated byte streams, fed to C in
random chunks, must give the same frames (offsets, lengths, verdicts, headers, every
decoded #330 / #52330 field) and the same count of garbage bytes.

The number of streams compared is written to build/fuzz/differential-pytest.json.
"""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any, Iterator

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bambi_fw.fuzz import differential as diff
from bambi_fw.mavlink import corpus
from bambi_fw.mavlink.corpus import ANCHOR_REALISTIC, ANCHOR_TESTSUITE, build_frame

ROOT = Path(__file__).resolve().parents[2]
COUNT_FILE = ROOT / "build" / "fuzz" / "differential-pytest.json"
_COUNT = {"streams": 0, "frames": 0, "accepted": 0}

SETTINGS = settings(max_examples=400, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@pytest.fixture(scope="module", autouse=True)
def _write_count() -> Iterator[None]:
    yield
    COUNT_FILE.parent.mkdir(parents=True, exist_ok=True)
    COUNT_FILE.write_text(json.dumps(_COUNT, indent=2) + "\n")


def _agree(stream: bytes, chunks: list[int] | tuple[int, ...] = ()) -> diff.Decoding:
    c, difference = diff.compare(stream, list(chunks))
    _COUNT["streams"] += 1
    _COUNT["frames"] += len(c.frames)
    _COUNT["accepted"] += sum(f.verdict == "ok" for f in c.frames)
    assert difference is None, f"{difference}\nstream: {stream.hex()}\nchunks: {list(chunks)}"
    return c


# ---- fixed regression vectors: the two frames of anchors-collision.md §5 -------------

@pytest.mark.parametrize("frame", [ANCHOR_TESTSUITE, ANCHOR_REALISTIC],
                         ids=["testsuite", "realistic"])
def test_anchor_frames_agree_alone_glued_and_split(frame: bytes) -> None:
    (f,) = _agree(frame).frames
    assert (f.verdict, f.length, f.header[8]) == ("ok", 179, corpus.ANCHOR_CRCS[frame])
    # glued to the other anchor, with garbage around, cut into 1-byte and 7-byte feeds;
    # the stray MAVLink 1 header (0xFE, len 1) swallows 9 bytes, then both resync alike
    stream = b"\x00garbage" + frame + ANCHOR_TESTSUITE + b"\xfe\x01" + frame + b"\xfd"
    c = _agree(stream, [1] * 40 + [7] * 60)
    assert [x.verdict for x in c.frames][:3] == ["ok", "ok", "bad_crc"]
    assert c.frames[2].length == 9
    # every single-bit flip of the frame is dropped by both
    for bit in range(0, 8 * len(frame), 97):
        b = bytearray(frame)
        b[bit // 8] ^= 1 << (bit % 8)
        _agree(bytes(b) + ANCHOR_REALISTIC)


def test_anchor_frames_decode_to_the_documented_values_on_both_sides() -> None:
    (t,) = diff.decode_pymavlink(ANCHOR_TESTSUITE).frames
    assert t.fields is not None
    assert t.fields[0] == 93372036854775807 and t.fields[2] == tuple(range(17651, 17723))
    (r,) = diff.decode_c(ANCHOR_REALISTIC).frames
    assert r.fields is not None and r.fields[2] == (500,) * 5 + (1001,) * 67 and r.fields[8] == 12


# ---- hypothesis-driven streams -------------------------------------------------------------

_IDS = sorted(corpus.message_classes())


@st.composite
def _frame(draw: Any) -> bytes:
    """A frame around arbitrary payload bytes, CRC usually right (any id of the dialect,
    #330 and #52330 more often, sometimes an unknown id, MAVLink 1 or 2, maybe signed)."""
    msgid = draw(st.one_of(st.sampled_from(_IDS), st.sampled_from([330, 52330]),
                           st.integers(0, (1 << 24) - 1)))
    payload = draw(st.one_of(st.binary(max_size=255), st.binary(min_size=150, max_size=170)))
    version = 1 if msgid < 256 and draw(st.booleans()) else 2
    signature = draw(st.none() | st.binary(min_size=13, max_size=13)) if version == 2 else None
    crc = draw(st.none() | st.none() | st.integers(0, 0xFFFF))
    return build_frame(msgid, payload, seq=draw(st.integers(0, 255)),
                       sysid=draw(st.integers(0, 255)), compid=draw(st.integers(0, 255)),
                       version=version, signature=signature, crc=crc,
                       compat=draw(st.sampled_from([0, 0, 1, 0x80])))


_POOL = diff.frame_pool()
_pool_frame = st.sampled_from(_POOL)
_garbage = st.binary(min_size=1, max_size=40)


@st.composite
def _mutated(draw: Any, part: Any) -> bytes:
    """A piece with 0..3 edits: bit flips, magic/garbage inserts, deletions, cuts,
    duplications, incompat-flag and length-byte pokes (differential.mutate)."""
    data = draw(part)
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    for _ in range(draw(st.integers(0, 3))):
        data = diff.mutate(data, rng)
    return data


_piece = st.one_of(_pool_frame, _frame(), _mutated(_pool_frame), _mutated(_frame()), _garbage)
_stream = st.lists(_piece, max_size=8).map(b"".join)
_chunks = st.lists(st.integers(1, 300), max_size=30)


@SETTINGS
@given(stream=_stream, chunks=_chunks)
def test_c_and_pymavlink_agree_on_glued_and_mutated_streams(stream: bytes,
                                                            chunks: list[int]) -> None:
    _agree(stream, chunks)


@SETTINGS
@given(stream=_mutated(_stream), chunks=_chunks)
def test_c_and_pymavlink_agree_after_mutating_the_whole_stream(stream: bytes,
                                                               chunks: list[int]) -> None:
    _agree(stream, chunks)


@settings(max_examples=200, deadline=None)
@given(stream=st.binary(max_size=600))
def test_c_and_pymavlink_agree_on_raw_bytes(stream: bytes) -> None:
    _agree(stream)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_c_and_pymavlink_agree_on_generated_streams(seed: int) -> None:
    rng = random.Random(seed)
    stream = diff.random_stream(rng)
    _agree(stream, diff.random_chunks(rng, len(stream)))


# ---- the comparison is not vacuous ------------------------------------------------------

def test_a_difference_is_detected() -> None:
    # GIVEN the C decoding of one stream and pymavlink's of a slightly different one
    c = diff.decode_c(ANCHOR_REALISTIC)
    p = diff.decode_pymavlink(ANCHOR_REALISTIC[:-1] + b"\x00")
    # THEN the comparison reports the verdict difference
    d = diff.first_difference(c, p)
    assert d is not None and "bad_crc" in d
    assert diff.first_difference(c, diff.decode_pymavlink(b"\x00" + ANCHOR_REALISTIC)) is not None


def test_the_one_documented_divergence_is_the_incompat_resync() -> None:
    # GIVEN a header with incompat_flags 0x02 announcing a length that covers a real frame
    inner = ANCHOR_REALISTIC
    stream = bytes([0xFD, len(inner) - 12, 0x02]) + inner
    # WHEN pymavlink alone parses it, it skips the announced length and loses the frame ...
    mav: Any = diff._fresh()
    raw = [m for m in (mav.parse_buffer(stream) or []) if m.get_type() != "BAD_DATA"]
    assert raw == []
    # ... while C (mavgen) drops 3 bytes and finds it; with that rule pymavlink agrees
    c = _agree(stream)
    assert [(f.verdict, f.offset) for f in c.frames] == [("bad_incompat", 0), ("ok", 3)]

"""The fuzz runner's reading of libFuzzer output, and the seed corpus / dictionary
(no fuzzing here: the campaign itself is `make fuzz` / `make fuzz-smoke`)."""

from __future__ import annotations

from pathlib import Path

from bambi_fw.fuzz.runner import STATIC_DICT, FuzzReport, _collect_findings, _parse_line
from bambi_fw.mavlink import corpus
from bambi_fw.mavlink.frames import FrameResult, decode_stream

LOG = """\
INFO: Loaded 1 modules   (1204 inline 8-bit counters): 1204 [0x55a1, 0x55b5),
#2	INITED cov: 310 ft: 2001 corp: 440/200Kb exec/s: 0 rss: 60Mb
#131072	pulse  cov: 400 ft: 5000 corp: 900/700Kb lim: 4096 exec/s: 6553 rss: 190Mb
#1500000	DONE   cov: 406 ft: 5735 corp: 1022/843Kb lim: 4096 exec/s: 5000 rss: 192Mb
stat::number_of_executed_units: 1500001
stat::average_exec_per_sec:     4999
stat::new_units_added:          3000
stat::peak_rss_mb:              193
"""


def test_status_and_final_stats_lines_are_read() -> None:
    rep = FuzzReport(seconds_requested=300)
    for line in LOG.splitlines():
        _parse_line(line, rep)
    assert (rep.executions, rep.exec_per_s, rep.edges, rep.features) == (1500001, 4999, 406, 5735)
    assert (rep.corpus_units, rep.corpus_bytes, rep.instrumented_edges) == (1022, 843 * 1024, 1204)
    assert (rep.new_units, rep.peak_rss_mb, rep.findings, rep.ok) == (3000, 193, [], True)


def test_sanitizer_reports_and_artifacts_become_findings(tmp_path: Path) -> None:
    rep = FuzzReport(seconds_requested=1)
    before = {"crash-old"}
    (tmp_path / "crash-old").write_bytes(b"x")
    for line in ["==1==ERROR: AddressSanitizer: heap-buffer-overflow on address 0x6020",
                 "native/src/bf_x.c:3:5: runtime error: signed integer overflow",
                 "artifact_prefix='a/'; Test unit written to a/crash-abc"]:
        _parse_line(line, rep)
    for name in ("crash-abc", "timeout-1", "slow-unit-2", "fuzz.log"):
        (tmp_path / name).write_bytes(b"x")
    _collect_findings(rep, tmp_path, before)
    assert sorted(f.kind for f in rep.findings) == ["crash", "timeout"]
    assert rep.findings[0].summary.startswith("ERROR: AddressSanitizer: heap-buffer-overflow")
    assert any(s.startswith("runtime error:") for s in rep.sanitizer_lines) and not rep.ok


def test_seed_corpus_covers_every_message_and_the_anchors(tmp_path: Path) -> None:
    n = corpus.write_seed_corpus(tmp_path / "seeds")
    files = [p.read_bytes() for p in (tmp_path / "seeds").iterdir()]
    assert n == len(files) > len(corpus.message_classes())
    streams = [f[corpus.CONFIG_BYTES:] for f in files]
    assert corpus.ANCHOR_TESTSUITE in streams and corpus.ANCHOR_REALISTIC in streams
    seen: set[int] = set()
    verdicts: set[FrameResult] = set()
    for s in streams:
        for fr in decode_stream(s):
            verdicts.add(fr.result)
            if fr.accepted:
                seen.add(fr.msgid)
    assert seen == set(corpus.message_classes())  # a valid frame of every message
    assert verdicts == set(FrameResult)            # and every way of being dropped
    # truncated #330 payloads and signed frames are in
    assert any(len(s) > 2 and s[1] < 158 and s[7:10] == b"\x4a\x01\x00" for s in streams)
    assert any(len(s) > 2 and s[0] == 0xFD and s[2] & 1 for s in streams)


def test_dictionary_lists_magics_ids_and_lengths(tmp_path: Path) -> None:
    n = corpus.write_dictionary(tmp_path / "d.dict", base=STATIC_DICT.read_text())
    text = (tmp_path / "d.dict").read_text()
    assert n == len(corpus.dictionary_entries()) + 11
    assert 'magic_v2="\\xfd"' in text and 'id_330="\\x4a\\x01\\x00"' in text
    assert 'len_167="\\xa7"' in text and 'id_52330="\\x6a\\xcc\\x00"' in text

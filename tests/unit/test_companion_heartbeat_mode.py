"""The companion's HEARTBEAT custom_mode word, by hand from its documented layout: bits 0-7 =
1 + the state's index in McState (0 = unknown), bits 8-23 = completed missions (mod 65536),
bits 24-31 = accepted starts (mod 256)."""

from __future__ import annotations

import pytest

from bambi_fw.companion.mission_controller import McState, companion_mode_starts, decode_companion_mode, \
    encode_companion_mode

STATES = list(McState)


def test_a_word_by_hand() -> None:
    # READY is McState's second member: 2; 3 completed, 5 started
    assert STATES.index(McState.READY) == 1
    assert encode_companion_mode(McState.READY, 3, 5) == 2 + (3 << 8) + (5 << 24) == 83_886_850
    assert encode_companion_mode(McState.READY, 3) == 2 + (3 << 8), "no start counted by default"


def test_counts_wrap_at_their_widths() -> None:
    assert encode_companion_mode(McState.INIT, 65536) == 1
    assert encode_companion_mode(McState.INIT, 65537, 257) == 1 + (1 << 8) + (1 << 24)
    assert encode_companion_mode(McState.INIT, 0xFFFF, 0xFF) == 0xFFFF_FF01


@pytest.mark.parametrize("state", STATES)
def test_every_state_round_trips(state: McState) -> None:
    for done, started in ((0, 0), (1, 1), (65535, 255), (300, 17)):
        word = encode_companion_mode(state, done, started)
        assert decode_companion_mode(word) == (state, done)
        assert companion_mode_starts(word) == started
        assert word & 0xFF == STATES.index(state) + 1


@pytest.mark.parametrize("low", [0, len(STATES) + 1, 0xFF])
def test_an_unknown_state_byte_decodes_to_none(low: int) -> None:
    assert decode_companion_mode(low | (7 << 8) | (9 << 24)) == (None, 7)


def test_the_first_and_last_state_bytes() -> None:
    assert decode_companion_mode(1) == (McState.INIT, 0)
    assert decode_companion_mode(len(STATES)) == (STATES[-1], 0)


def test_completed_missions_take_bits_8_to_23_only() -> None:
    assert decode_companion_mode(2 | (0xFFFF << 8) | (0xAB << 24)) == (McState.READY, 0xFFFF)
    assert decode_companion_mode(2 | (1 << 8)) == (McState.READY, 1)
    assert decode_companion_mode(2 | (1 << 24)) == (McState.READY, 0)

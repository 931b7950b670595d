"""The bambi-fw entry point: every command imports and answers --help."""

from __future__ import annotations

import pytest

from bambi_fw import cli


def test_every_command_module_imports() -> None:
    mods, broken = cli._commands()
    assert not broken, {k: repr(v) for k, v in broken.items()}
    names = {m.NAME for m in mods}
    for expected in ("demo", "plan", "trajectory", "sim", "fuzz", "cross-check", "bench",
                     "campaign", "sitl", "companion", "mission"):
        assert expected in names


@pytest.mark.parametrize("name", sorted(m.NAME for m in cli._commands()[0]))
def test_help_exits_zero(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main([name, "--help"])
    assert exc.value.code == 0
    assert "usage: bambi-fw " + name in capsys.readouterr().out


def test_unknown_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main(["no-such-command"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err

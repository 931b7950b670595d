"""The smoke mutation set (tests/mutation/smoke.py): every mutant must be killed.

One copy of the tree (tests/mutation/scratch.py) serves the whole set: each mutant is
written into it, the C core rebuilt through its CFFI build when a .c file changed, the
mutant's tests run there (pytest -x), and the file restored. The tree under test is never
modified. The copy first passes every selected test unmutated, so a kill is the mutant's.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.mutation.modules import RUN_ENV
from tests.mutation.scratch import ScratchTree
from tests.mutation.smoke import SMOKE, SmokeMutant

TIMEOUT_S = 300.0


@pytest.fixture(scope="module")
def tree() -> Iterator[ScratchTree]:
    with ScratchTree() as t:
        yield t


def test_smoke_set_is_well_formed(tree: ScratchTree) -> None:
    assert len({m.ident for m in SMOKE}) == len(SMOKE) >= 24
    for m in SMOKE:
        assert tree.read(m.path).count(m.old) == 1, f"{m.ident}: 'old' must occur once in {m.path}"
        assert m.old != m.new


def test_unmutated_copy_passes_the_smoke_tests(tree: ScratchTree) -> None:
    selection = sorted({t for m in SMOKE for t in m.tests})
    run = tree.pytest(selection, TIMEOUT_S, extra_env=RUN_ENV)
    assert run.outcome == "survived", f"the unmutated copy fails:\n{run.tail}"


@pytest.mark.parametrize("mutant", SMOKE, ids=[m.ident for m in SMOKE])
def test_mutant_is_killed(tree: ScratchTree, mutant: SmokeMutant) -> None:
    original = tree.read(mutant.path)
    try:
        tree.write(mutant.path, original.replace(mutant.old, mutant.new))
        if mutant.is_c:
            ok, log = tree.build(("native",))
            assert ok, f"{mutant.ident} does not compile:\n{log}"
        run = tree.pytest(list(mutant.tests), TIMEOUT_S, extra_env=RUN_ENV)
    finally:
        tree.write(mutant.path, original)
        if mutant.is_c:
            assert tree.build(("native",))[0]
    assert run.outcome == "killed", f"{mutant.ident} ({mutant.why}) {run.outcome}:\n{run.tail}"

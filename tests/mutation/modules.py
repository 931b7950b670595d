"""What ``make mutate`` mutates, grouped into the report's modules, and which tests it runs.

Python modules are mutated by mutmut, file by file; mutmut runs, per mutant, only the tests
that called the mutated function (it records that in a first, traced run of the selection).
``*/plot.py`` (drawing) and ``errors.py`` (exception classes) are left out, as are mutations of
string contents (mutmut's ``string.*``: the wording of a message; which field an error names
is checked through the names, which are not strings mutmut changes).
"""

from __future__ import annotations

#: report module -> Python files (relative to the tree)
PYTHON_MODULES: dict[str, list[str]] = {
    "avoidance": ["bambi_fw/avoidance/convert.py", "bambi_fw/avoidance/messages.py",
                  "bambi_fw/avoidance/module.py", "bambi_fw/avoidance/params.py"],
    "frames": ["bambi_fw/mavlink/frames.py"],
    "coverage": ["bambi_fw/coverage/camera.py", "bambi_fw/coverage/field.py",
                 "bambi_fw/coverage/planner.py"],
    "trajectory": ["bambi_fw/trajectory/csv_io.py", "bambi_fw/trajectory/feasible.py",
                   "bambi_fw/trajectory/geometry.py", "bambi_fw/trajectory/profile.py",
                   "bambi_fw/trajectory/thesis.py", "bambi_fw/trajectory/types.py"],
    "companion": ["bambi_fw/companion/flight_controller.py",
                  "bambi_fw/companion/mission_controller.py", "bambi_fw/companion/trigger.py",
                  "bambi_fw/companion/vehicle.py"],
    "campaign": ["bambi_fw/campaign/driver.py", "bambi_fw/campaign/shards.py"],
}

#: the C core, one report module per source file
C_FILES: list[str] = [
    "native/src/bf_avoidance.c", "native/src/bf_brake.c", "native/src/bf_frame.c",
    "native/src/bf_lpf.c", "native/src/bf_math.c", "native/src/bf_obstacle.c",
    "native/src/bf_saturate.c",
]

#: every test that exercises the C core in this process, fastest first (pytest -x stops at
#: the first failure, so a mutant is usually killed by a unit test in seconds)
C_TESTS: list[str] = [
    "tests/unit/test_avoidance_conventions.py", "tests/unit/test_avoidance_braking.py",
    "tests/unit/test_frame.py", "tests/unit/test_api_validation.py", "tests/unit/test_dialect.py",
    "tests/unit/test_math.py",
    "tests/property/test_avoidance_properties.py", "tests/property/test_frame_boundary.py",
    "tests/differential/test_frame_pymavlink.py", "tests/differential/test_avoidance_vs_reference.py",
]

#: the selection mutmut traces and draws from (in-process tests only: a subprocess imports the
#: unmutated package, so it could only slow a run down). The C-vs-reference differentials are
#: left out: they check the C core, which no Python mutant changes, and cost a minute a mutant.
#: The in-process supervision flights (tests/integration/test_companion_supervision.py) are left
#: out too: under a load of 10 on 2 cores two of their cases failed unmutated in mutmut's
#: first run (an exception in LANDING, a death in FC_REACHED_HOME: the ground station never saw
#: the companion's CRITICAL notice), and a mutant must not be "killed" by chance; the companion's state machines are covered by the fake-vehicle unit tests and the
#: stateful protocol property
PYTHON_TESTS: list[str] = [
    "tests/unit", "tests/property", "tests/differential/test_frame_pymavlink.py",
]

#: left out of the selection: the instruction-count bench reads the objects of the installed
#: build (not mutmut's copy), and tests no module mutated here
PYTHON_TESTS_IGNORED: list[str] = ["tests/unit/test_bench.py"]
#: deselected: a warning's stacklevel counts frames, and mutmut's trampoline adds one between
#: the caller and the warning, so the test that the warning points at the caller fails
#: unmutated under mutmut (a mutant of that stacklevel then survives; it is applied to the
#: file and this test run outside mutmut)
PYTHON_TESTS_DESELECTED: list[str] = [
    "tests/unit/test_campaign_shards.py::test_the_damaged_shard_warning_points_at_the_caller",
]

#: environment of every mutation run: the differential at 20,000 messages per case instead
#: of 100,000 (it then still checks every status path; the full size is `make test`'s)
RUN_ENV: dict[str, str] = {"BAMBI_DIFF_MESSAGES": "20000", "CI": "true"}

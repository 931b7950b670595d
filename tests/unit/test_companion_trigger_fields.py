"""MissionTrigger.from_command: the documented 2720 parameter layout, unchecked.

param1 start (1) / stop (anything else is not a start), param2 take-off altitude above home,
param3/param4 orthophoto latitude/longitude, param5 its altitude AMSL, param6 scanning
altitude above ground, param7 the smallest footprint side.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from bambi_fw.companion.trigger import MissionTrigger


@dataclass
class Cmd:
    param1: float
    param2: float = 12.5
    param3: float = 46.4529
    param4: float = 11.4909
    param5: float = 1460.25
    param6: float = 18.0
    param7: float = 7.75


@pytest.mark.parametrize("p1, start", [(1.0, True), (0.0, False), (2.0, False), (-1.0, False), (0.5, False)])
def test_from_command_maps_each_parameter_to_its_field(p1: float, start: bool) -> None:
    t = MissionTrigger.from_command(Cmd(p1))
    assert t.start is start
    assert (t.takeoff_alt_m, t.ortho_lat_deg, t.ortho_lon_deg, t.ortho_alt_amsl_m, t.scan_alt_m,
            t.footprint_min_m) == (12.5, 46.4529, 11.4909, 1460.25, 18.0, 7.75)


def test_from_command_keeps_values_unchecked() -> None:
    t = MissionTrigger.from_command(Cmd(1.0, param2=-5.0, param3=123.0, param4=-999.0, param5=0.0, param6=1e9,
                                        param7=-1.0))
    assert t == MissionTrigger(True, -5.0, 123.0, -999.0, 0.0, 1e9, -1.0)

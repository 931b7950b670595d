"""Encounter campaigns: the avoidance module's safety envelope from many randomized flights.

space (declared parameter space, deterministic sampling per (seed, index)), encounter (one
closed-loop run in :mod:`bambi_fw.sim`), shards (incremental CSV results), driver (Dask
distributed), report (collision rate with confidence intervals, envelope maps).
"""

from bambi_fw.campaign.space import DEFAULT_BOUNDS, Encounter, SpaceBounds, sample

__all__ = ["DEFAULT_BOUNDS", "Encounter", "SpaceBounds", "sample"]

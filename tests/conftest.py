"""Shared pytest configuration.

Under CI (CI=true) hypothesis runs derandomized, so a green run is reproducible;
locally it explores new examples every run and keeps failures in its database.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

"""Shared pytest configuration.

Under CI (CI=true) hypothesis runs derandomized, so a green run is reproducible;
locally it explores new examples every run and keeps failures in its database.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

# tqdm's default write lock includes a multiprocessing lock, shared by every process forked
# from the one that made it. The mutation runs fork each mutant's tests from one parent and
# kill those that time out, so a killed run can leave that lock held and every later run hang
# in tqdm: the test process gets a plain per-process lock instead.
import threading  # noqa: E402

import tqdm  # noqa: E402

tqdm.tqdm.set_lock(threading.RLock())

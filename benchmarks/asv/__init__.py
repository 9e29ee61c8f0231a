"""The airspeed velocity (asv) suite: speed of skyroute and ratios to its peers, tracked commit by commit.

Each module pairs skyroute with the peer that computes the same thing where
one exists (SciPy, scikit-image, pyastar2d, NumPy): the ``track_*``
benchmarks return the ratio of the two times measured side by side in one
process, so that a slower or busier machine moves both. A benchmark whose
API is missing at the commit being measured raises ``NotImplementedError``
in its setup, which asv reports as skipped. See docs/performance.md.
"""

import os

# Reported timings use two threads; set before Numba starts in this process.
os.environ.setdefault("NUMBA_NUM_THREADS", "2")

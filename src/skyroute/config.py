"""Tolerances and switches of skyroute, in one place.

Each constant says what it guards; modules import it from here rather than
writing the number again.
"""

from __future__ import annotations

#: Slack, metres (or states), when a float sum is compared with a bound or
#: another sum: sums of the same steps in another order differ in the last bits.
BOUND_SLACK = 1e-9

#: Change of a metric along an alpha sweep below which it counts as unchanged
#: (metres, percent, states or seconds).
TREND_SLACK = 1e-9

#: Relative and absolute tolerance when two computations of one metric are
#: compared (a planned trajectory against :func:`skyroute.evaluate`).
SAME_METRIC_RTOL = 1e-12
SAME_METRIC_ATOL = 1e-9

#: Relative tolerance on the regularity of a grid read from point rows
#: (cell centres must lie on one square lattice to this fraction of a cell).
GRID_REGULARITY_RTOL = 1e-6

#: Floor of a linear gain before it is taken in dB (a null of an array factor).
LINEAR_GAIN_FLOOR = 1e-30

#: Largest text inputs read whole: a scenario TOML and a pairs CSV, bytes.
MAX_SCENARIO_BYTES = 1 << 20
MAX_PAIRS_BYTES = 256 << 20
MAX_FLIGHT_BYTES = 256 << 20
MAX_SITES_BYTES = 256 << 20

#: A sweep larger than any of these asks for ``--yes`` before it starts:
#: runs, estimated seconds, and estimated memory as a share of what is available.
SWEEP_MAX_RUNS = 20_000
SWEEP_MAX_SECONDS = 3600.0
SWEEP_MAX_MEMORY_SHARE = 0.5
#: Pairs a sweep job holds before the next change of source starts a new one: the unit of work of a
#: cluster's task. Consecutive pairs from one source stay in one job, so they share one search.
SWEEP_JOB_PAIRS = 32
#: Pairs a sweep draws (metric curves, one path figure each); metrics.csv holds them all.
SWEEP_FIGURE_PAIRS = 12
#: Distinct paths a panel of a sweep's path figure draws at most: those of the smallest and the
#: largest alpha and evenly between (beyond 8 the lines' colours repeat).
SWEEP_FIGURE_PATHS = 8

#: Memory a label search may take when no budget is given, as a share of what is available.
LABEL_MEMORY_SHARE = 0.5

#: Range-step rounding when an alpha range ``start:stop:step`` is expanded.
RANGE_SLACK = 1e-9

#: Seconds between two progress lines that ``--progress`` writes to a standard error that is not a
#: terminal (a log file): often enough to show a long run is alive, rarely enough to stay readable.
PROGRESS_EVERY_S = 5.0

#: Planning speed when none is given, m/s (a choice; see ``docs/planning.md``).
DEFAULT_SPEED_MPS = 10.0

#: A simulated measurement campaign's shadow fading unless told otherwise (skyroute.experiments.campaign):
#: standard deviation dB (issue 22's stated setting), and horizontal and vertical decorrelation distances m.
CAMPAIGN_SHADOW_STD_DB = 6.0
CAMPAIGN_SHADOW_DECORRELATION_M = 50.0
CAMPAIGN_SHADOW_VERTICAL_DECORRELATION_M = 50.0

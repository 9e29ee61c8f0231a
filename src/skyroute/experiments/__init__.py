"""Studies built on the planners: alpha sweeps and the paper's reproduction."""

from .sweep import Pair, Run, parse_alphas, read_pairs, sweep, write_metrics

__all__ = ["Pair", "Run", "parse_alphas", "read_pairs", "sweep", "write_metrics"]

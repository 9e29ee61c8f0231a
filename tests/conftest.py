from pathlib import Path

import numpy as np
import pytest

from skyroute import QualityMap

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
MOVINGAI = DATA / "movingai"


@pytest.fixture
def strip():
    """The worked example of docs/planning.md: 3 x 1 cells, the middle one in outage."""
    return QualityMap.from_outage(np.array([[False], [True], [False]]), resolution_m=10.0)


@pytest.fixture
def wall_map():
    """5 x 5, an outage wall across x = 2 with a gap at the top row."""
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)

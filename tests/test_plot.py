"""Figures a person reads: a key for served and outage cells, whole markers at the edge, the bound named."""

import numpy as np

from skyroute import QualityMap, plan
from skyroute.plot import plot_pair_panels, plot_paths, plot_radio_map
from skyroute.radio import Scenario, compute


def _texts(fig):
    out = []
    for ax in fig.axes:
        for legend in [c for c in ax.get_children() if c.__class__.__name__ == "Legend"]:
            out += [t.get_text() for t in legend.get_texts()]
    return out + [t.get_text() for t in fig.texts]


def _qm():
    mask = np.zeros((20, 10), dtype=bool)
    mask[8:12, :8] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


def test_every_map_figure_has_a_key_for_served_and_outage_cells():
    qm = _qm()
    t = plan(qm, (0, 0), (19, 0), alpha=2.0)
    texts = _texts(plot_paths(qm, [t]))
    assert "served (84 %)" in texts and "outage (16 %)" in texts
    radio = compute(Scenario.paper().replace(area={"cells": (12, 12)}))
    assert any(s.startswith("outage, below -3 dB") for s in _texts(plot_radio_map(radio)))


def test_edge_markers_are_not_clipped_and_a_bound_is_named():
    qm = _qm()
    t = plan(qm, (0, 0), (19, 0), max_qod_s=1.0)
    fig = plot_paths(qm, [t], title="shortest path with --max-qod-s 1")
    markers = [line for line in fig.axes[0].get_lines() if line.get_marker() in ("o", "*")]
    assert len(markers) == 2 and not any(m.get_clip_on() for m in markers)
    assert any(s.startswith("shortest within the bound") for s in _texts(fig))


def test_a_figure_that_shows_some_alphas_says_so():
    qm = _qm()
    paths = [plan(qm, (0, 0), (19, 0), alpha=a) for a in (1.0, 3.0)]
    fig = plot_pair_panels(qm, [("a", paths)], note="2 of 9 alphas shown (1, 3)")
    assert "2 of 9 alphas shown (1, 3)" in _texts(fig)

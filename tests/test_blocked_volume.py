"""Blocked cells in a quality volume: every search against scipy's Dijkstra on a graph without them, built here.

The graph (``oracles.volume_edges``) has no node in a blocked cell and no
move whose box (the axis-aligned box spanned by its two end cells) holds
one, whatever corner_cutting says (docs/airspace.md).
"""

import math

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from oracles import pareto_front, volume_edges, volume_field

import skyroute
from skyroute import InvalidInputError, NoPathError, QualityVolume

RES = 10.0


@st.composite
def blocked_case(draw):
    n, m, nk = draw(st.integers(1, 7)), draw(st.integers(1, 7)), draw(st.integers(1, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    outage = rng.random((n, m, nk)) < draw(st.floats(0.0, 0.6))
    # Two zones, so that a refusal may have to name both.
    zones = [rng.random((n, m, nk)) < draw(st.floats(0.0, 0.35)) for _ in range(2)]
    altitudes = np.cumsum(rng.uniform(5.0, 60.0, nk)) + 30.0
    serving = rng.integers(0, 3, (n, m, nk)) if draw(st.booleans()) else None
    limits = {}
    if nk > 1 and draw(st.booleans()):
        # A floor or a ceiling between two layers, so that some layer is left out.
        k = int(rng.integers(0, nk - 1))
        between = float((altitudes[k] + altitudes[k + 1]) / 2)
        limits = {"max_altitude_m": between} if draw(st.booleans()) else {"min_altitude_m": between}
    src = tuple(int(rng.integers(0, s)) for s in (n, m, nk))
    dsts = [tuple(int(rng.integers(0, s)) for s in (n, m, nk)) for _ in range(3)]
    if n >= 3 and draw(st.booleans()):
        # A zone across the volume between the source and the first destination, through every layer
        # but perhaps the top one: it cuts them apart unless the flight may go over it.
        row = int(rng.integers(1, n - 1))
        zones[1][row, :, : nk - int(rng.integers(0, 2))] = True
        src = (int(rng.integers(0, row)), *src[1:])
        dsts[0] = (int(rng.integers(row + 1, n)), *dsts[0][1:])
    if draw(st.integers(0, 3)):
        # Mostly endpoints a flight may use, so that most examples search (the others check the refusal):
        # in an allowed layer, served, outside the zones.
        lo, hi = limits.get("min_altitude_m", -math.inf), limits.get("max_altitude_m", math.inf)
        layers = np.flatnonzero((altitudes >= lo) & (altitudes <= hi))
        src, *dsts = [c if c[2] in layers else (*c[:2], int(rng.choice(layers))) for c in (src, *dsts)]
        for cell in (src, *dsts):
            outage[cell] = zones[0][cell] = zones[1][cell] = False
    rules = dict(
        alpha=draw(st.sampled_from([1.0, 2.5, math.inf])),
        vertical=draw(st.sampled_from(["any", "column"])),
        neighbours=draw(st.sampled_from([8, 4])),
        corner_cutting=draw(st.booleans()),
        climb_cost=draw(st.sampled_from([0.0, 0.7])),
        descent_cost=draw(st.sampled_from([0.0, 0.3])),
        handover_cost=draw(st.sampled_from([0.0, 4.0])) if serving is not None else 0.0,
        **limits,
    )
    return outage, zones, altitudes, serving, src, dsts, rules


def _volume(outage, zones, altitudes, serving):
    """The volume with the no-fly zones 'zone0' and 'zone1', and its blocked cells (checked: their union)."""
    qv = QualityVolume.from_outage(outage, RES, altitudes, serving_cell=serving)
    for n, zone in enumerate(zones):
        qv = qv.with_blocked(zone, name=f"zone{n}", kind="zone")
    blocked = zones[0] | zones[1]
    assert np.array_equal(qv.blocked, blocked)
    return qv, blocked


def _allowed(altitudes, rules):
    lo, hi = rules.get("min_altitude_m", -math.inf), rules.get("max_altitude_m", math.inf)
    return (altitudes >= lo) & (altitudes <= hi)


def _edges(outage, blocked, altitudes, serving, rules):
    edges = volume_edges(
        outage, serving, altitudes, RES, rules["alpha"], rules["climb_cost"], rules["descent_cost"],
        rules["handover_cost"], rules["vertical"], rules["corner_cutting"], blocked=blocked,
        neighbours=rules["neighbours"], allowed=_allowed(altitudes, rules),
    )  # fmt: skip
    return edges


def _field(outage, blocked, altitudes, serving, src, rules):
    return volume_field(
        outage, serving, altitudes, RES, src, rules["alpha"], rules["climb_cost"], rules["descent_cost"],
        rules["handover_cost"], rules["vertical"], rules["corner_cutting"], blocked=blocked,
        neighbours=rules["neighbours"], allowed=_allowed(altitudes, rules),
    )  # fmt: skip


def _refusal(blocked, outage, altitudes, rules, src, dst):
    """The error a plan from `src` to `dst` must raise before any search, or None."""
    allowed = _allowed(altitudes, rules)
    if blocked[src] or blocked[dst]:
        return InvalidInputError, "which no flight may enter"
    for cell in (src, dst):
        if not allowed[cell[2]]:
            return InvalidInputError, "outside the allowed altitudes"
        if math.isinf(rules["alpha"]) and outage[cell]:
            return NoPathError, "alpha = inf forbids entering outage"
    return None


def _no_path_sentence(reached, zones, outage, allowed, alpha, src, dst):
    """The refusal of a flight to `dst` when the source reaches only `reached`: what borders those cells, named."""
    from scipy.ndimage import binary_dilation

    ring = binary_dilation(reached, structure=np.ones((3, 3, 3), dtype=bool)) & ~reached
    labels = [f"the no-fly zone 'zone{n}'" for n, zone in enumerate(zones) if (ring & zone).any()]
    layers = reached.any(axis=(0, 1))
    if (layers[1:] & ~allowed[:-1]).any():
        labels.append("the floor")
    if (layers[:-1] & ~allowed[1:]).any():
        labels.append("the ceiling")
    if math.isinf(alpha) and (ring & outage).any():
        labels.append("the outage cells that alpha = inf forbids")
    if not (zones[0] | zones[1])[:, :, allowed].any():
        return None  # no blocked cell where the flight may go: the sentence of the searches without zones
    named = labels[0] if len(labels) == 1 else ", ".join(labels[:-1]) + " and " + labels[-1]
    return f"no path from {src} to {dst}: every cell reachable from {src} is closed off by {named}."


def _check_no_path(err, ref, zones, outage, altitudes, rules, src, dst):
    assert isinstance(err, NoPathError), err
    expected = _no_path_sentence(np.isfinite(ref), zones, outage, _allowed(altitudes, rules), rules["alpha"], src, dst)
    if expected is None:
        assert "every path crosses outage or leaves the allowed altitudes" in str(err)
    else:
        assert str(err) == expected


def _check_path(cells, src, dst, cost, edges_at, blocked):
    """`cells` go from src to dst by moves of the graph (each one allowed: no blocked cell, no blocked box)."""
    assert tuple(cells[0]) == src and tuple(cells[-1]) == dst
    assert not blocked[tuple(cells.T)].any()
    total = 0.0
    for u, v in zip(map(tuple, cells[:-1]), map(tuple, cells[1:]), strict=True):
        assert (u, v) in edges_at, f"the move {u} -> {v} is not allowed"
        total += edges_at[(u, v)]
    assert cost == pytest.approx(total, rel=1e-9, abs=1e-9)


@settings(max_examples=150, deadline=None)
@given(blocked_case())
def test_plans_fields_and_many_plans_equal_scipy_on_the_graph_without_blocked_cells(case):
    outage, zones, altitudes, serving, src, dsts, rules = case
    qv, blocked = _volume(outage, zones, altitudes, serving)
    edges_at = {(u, v): cost for u, v, _, cost, _ in _edges(outage, blocked, altitudes, serving, rules)}
    ref = _field(outage, blocked, altitudes, serving, src, rules)
    dst = dsts[0]
    refused = _refusal(blocked, outage, altitudes, rules, src, dst)
    event("refused" if refused else "no path" if math.isinf(ref[dst]) else "planned")
    event(f"{rules['vertical']}, {rules['neighbours']} neighbours, corner cutting {rules['corner_cutting']}")
    for algorithm in ("dijkstra", "astar"):
        if refused is not None:
            with pytest.raises(refused[0], match=refused[1]):
                skyroute.plan(qv, src, dst, algorithm=algorithm, **rules)
            continue
        if math.isinf(ref[dst]):
            with pytest.raises(NoPathError) as err:
                skyroute.plan(qv, src, dst, algorithm=algorithm, **rules)
            _check_no_path(err.value, ref, zones, outage, altitudes, rules, src, dst)
            continue
        t = skyroute.plan(qv, src, dst, algorithm=algorithm, **rules)
        assert t.cost == pytest.approx(ref[dst], rel=1e-9, abs=1e-9)
        _check_path(t.cells, src, dst, t.cost, edges_at, blocked)

    # Many plans from one source: each as plan gives it, or its error.
    src_refused = _refusal(blocked, outage, altitudes, rules, src, src)
    allowed = _allowed(altitudes, rules)
    # A blocked destination or one outside the altitudes refuses the whole call; one in outage at
    # alpha = inf fails on its own.
    ends = [d for d in dsts if not blocked[d] and allowed[d[2]]]
    if src_refused is None and ends:
        many = skyroute.plan_many(qv, [(src, d) for d in ends], return_errors=True, **rules)
        for d, got in zip(ends, many, strict=True):
            if math.isinf(ref[d]) and math.isinf(rules["alpha"]) and outage[d]:
                assert isinstance(got, NoPathError) and "alpha = inf forbids" in str(got)
            elif math.isinf(ref[d]):
                _check_no_path(got, ref, zones, outage, altitudes, rules, src, d)
            else:
                assert got.cost == pytest.approx(ref[d], rel=1e-9, abs=1e-9)
                _check_path(got.cells, src, d, got.cost, edges_at, blocked)

    # The distance field: every cell's cost, and the path to each reached cell.
    field_rules = {k: v for k, v in rules.items() if k != "alpha"}
    if src_refused is not None:
        with pytest.raises(src_refused[0], match=src_refused[1]):
            skyroute.distance_field(qv, src, alpha=rules["alpha"], **field_rules)
        return
    field = skyroute.distance_field(qv, src, alpha=rules["alpha"], **field_rules)
    assert np.array_equal(np.isinf(field.cost), np.isinf(ref))
    assert np.allclose(field.cost[np.isfinite(ref)], ref[np.isfinite(ref)], rtol=1e-9, atol=1e-9)
    for cell in map(tuple, np.argwhere(np.isfinite(ref))[:5]):
        _check_path(field.path_to(cell), src, cell, float(field.cost[cell]), edges_at, blocked)
    for cell in (tuple(int(v) for v in c) for c in np.argwhere(np.isinf(ref) & ~blocked & ~outage)[:2]):
        with pytest.raises(NoPathError) as err:
            field.path_to(cell)
        _check_no_path(err.value, ref, zones, outage, altitudes, rules, src, cell)


@settings(max_examples=200, deadline=None)
@given(blocked_case())
def test_the_volume_front_equals_the_brute_force_front_on_the_graph_without_blocked_cells(case):
    outage, zones, altitudes, _, src, dsts, rules = case
    qv, blocked = _volume(outage, zones, altitudes, None)
    # The front has no alpha, no climb, descent or handover costs (lengths and outage distances only) and
    # the 8 in-layer moves.
    kept = {k: rules[k] for k in ("vertical", "corner_cutting", "min_altitude_m", "max_altitude_m") if k in rules}
    plain = dict(kept, alpha=1.0, climb_cost=0.0, descent_cost=0.0, handover_cost=0.0, neighbours=8)
    edges = _edges(outage, blocked, altitudes, None, plain)
    dst = dsts[0]
    refused = _refusal(blocked, outage, altitudes, plain, src, dst)
    if refused is not None:
        with pytest.raises(refused[0], match=refused[1]):
            skyroute.pareto(qv, src, dst, **kept)
        return
    ref = pareto_front(edges, src, dst)
    event(f"a front of {len(ref)} points" if len(ref) < 3 else "a front of 3 points or more")
    if not ref:
        with pytest.raises(NoPathError) as err:
            skyroute.pareto(qv, src, dst, **kept)
        reached = _field(outage, blocked, altitudes, None, src, plain)
        _check_no_path(err.value, reached, zones, outage, altitudes, plain, src, dst)
        return
    front = skyroute.pareto(qv, src, dst, **kept)
    got = [(t.length_m, t.outage_m) for t in front]
    assert len(got) == len(ref)
    for (length, out), (rl, ro) in zip(got, ref, strict=True):
        assert length == pytest.approx(rl, rel=1e-9, abs=1e-9) and out == pytest.approx(ro, rel=1e-9, abs=1e-9)
    lengths = {(u, v): step for u, v, step, _, _ in edges}
    for t in front:
        _check_path(t.cells, src, dst, t.length_m, lengths, blocked)


def _tower():
    """A 5 x 5 x 3 volume, all served, with the no-fly zone 'tower' across rows 2 of its two lower layers."""
    qv = QualityVolume.from_outage(np.zeros((5, 5, 3), dtype=bool), RES, [30.0, 60.0, 90.0])
    zone = np.zeros((5, 5, 3), dtype=bool)
    zone[2, :, :2] = True
    return qv.with_blocked(zone, name="tower", kind="zone")


def test_an_endpoint_in_a_blocked_cell_is_one_sentence_naming_the_zone():
    qv = _tower()
    for kwargs in ({}, {"algorithm": "astar"}):
        with pytest.raises(InvalidInputError) as err:
            skyroute.plan(qv, (2, 1, 0), (4, 4, 0), **kwargs)
        assert str(err.value) == "the source (2, 1, 0) lies in the no-fly zone 'tower', which no flight may enter."
    with pytest.raises(InvalidInputError, match=r"^the destination \(2, 3, 1\) lies in the no-fly zone 'tower'"):
        skyroute.pareto(qv, (0, 0, 0), (2, 3, 1))
    with pytest.raises(InvalidInputError, match=r"^the destination \(2, 0, 0\) lies in the no-fly zone 'tower'"):
        skyroute.plan_many(qv, [((0, 0, 0), (4, 4, 0)), ((0, 0, 0), (2, 0, 0))])
    field = skyroute.distance_field(qv, (0, 0, 0))
    assert np.isinf(field.cost[qv.blocked]).all() and np.isfinite(field.cost[~qv.blocked]).all()
    with pytest.raises(InvalidInputError, match="lies in the no-fly zone 'tower'"):
        field.path_to((2, 2, 1))


def test_a_zone_under_the_ceiling_cuts_the_flight_off_and_the_refusal_names_both():
    qv = _tower()
    over = skyroute.plan(qv, (0, 0, 0), (4, 4, 0))
    assert over.cells[:, 2].max() == 2  # the way round is over the zone
    for plan in (skyroute.plan, skyroute.pareto):
        with pytest.raises(NoPathError) as err:
            plan(qv, (0, 0, 0), (4, 4, 0), max_altitude_m=60.0)
        assert str(err.value) == (
            "no path from (0, 0, 0) to (4, 4, 0): every cell reachable from (0, 0, 0) is closed off by the no-fly "
            "zone 'tower' and the ceiling."
        )
    # From above the zone with a floor at 60 m the flight stays in layers 1 and 2: the floor is named
    # only where it borders the reached cells, and then the ceiling is not.
    zone = np.zeros((5, 5, 3), dtype=bool)
    zone[2, :, 1:] = True
    low = QualityVolume.from_outage(np.zeros((5, 5, 3), dtype=bool), RES, [30.0, 60.0, 90.0])
    low = low.with_blocked(zone, name="bridge", kind="zone")
    with pytest.raises(NoPathError, match=r"is closed off by the no-fly zone 'bridge' and the floor\."):
        skyroute.plan(low, (0, 0, 1), (4, 4, 2), min_altitude_m=50.0)
    # Without a ceiling there is no such wall: the flight goes over the zone.
    assert skyroute.plan(low, (0, 0, 1), (4, 4, 2)).cells[:, 2].min() == 0


def test_a_cut_off_names_every_zone_that_borders_the_reached_cells_and_the_outage_of_alpha_inf():
    outage = np.zeros((6, 6, 1), dtype=bool)
    outage[2, 0:3, 0] = True  # a wall of outage below the source ...
    a = np.zeros((6, 6, 1), dtype=bool)
    a[0:3, 3, 0] = True  # ... and a zone beside it
    far = np.zeros((6, 6, 1), dtype=bool)
    far[5, 5, 0] = True  # a zone that does not border the source's cells
    qv = QualityVolume.from_outage(outage, RES, [60.0]).with_blocked(a, name="a", kind="zone")
    qv = qv.with_blocked(far, name="far", kind="zone")
    with pytest.raises(NoPathError) as err:
        skyroute.plan(qv, (0, 0, 0), (4, 4, 0), alpha=math.inf)
    assert str(err.value) == (
        "no path from (0, 0, 0) to (4, 4, 0): every cell reachable from (0, 0, 0) is closed off by the no-fly "
        "zone 'a' and the outage cells that alpha = inf forbids."
    )
    # At a finite alpha the outage is crossed: the flight goes through it, never through the zone.
    t = skyroute.plan(qv, (0, 0, 0), (4, 4, 0), alpha=2.0)
    assert t.outage_m > 0 and not qv.blocked[tuple(t.cells.T)].any()


@pytest.mark.parametrize("corner_cutting", [True, False])
def test_a_slanted_diagonal_never_passes_a_blocked_cell_of_its_box(corner_cutting):
    # Two layers of 2 x 2; the only way from (0, 0, 0) to (1, 1, 1) is the slanted diagonal, whose box
    # holds the 6 other cells. One blocked cell of them, not an end, refuses the move.
    for corner in [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1)]:
        zone = np.zeros((2, 2, 2), dtype=bool)
        zone[corner] = True
        qv = QualityVolume.from_outage(np.zeros((2, 2, 2), dtype=bool), RES, [60.0, 70.0]).with_blocked(zone)
        for algorithm in ("dijkstra", "astar"):
            t = skyroute.plan(qv, (0, 0, 0), (1, 1, 1), algorithm=algorithm, corner_cutting=corner_cutting)
            assert len(t.cells) > 2 and not zone[tuple(t.cells.T)].any(), corner  # no one-move flight
            steps = np.abs(np.diff(t.cells, axis=0))
            for (i, j, k), (a, b, c) in zip(t.cells[:-1], t.cells[1:], strict=True):
                box = zone[min(i, a) : max(i, a) + 1, min(j, b) : max(j, b) + 1, min(k, c) : max(k, c) + 1]
                assert not box.any(), (corner, t.cells.tolist())
            assert (steps.max(axis=1) == 1).all()
        for t in skyroute.pareto(qv, (0, 0, 0), (1, 1, 1), corner_cutting=corner_cutting):
            assert len(t.cells) > 2
    free = QualityVolume.from_outage(np.zeros((2, 2, 2), dtype=bool), RES, [60.0, 70.0])
    assert len(skyroute.plan(free, (0, 0, 0), (1, 1, 1)).cells) == 2  # unblocked: the one slanted move
    # A blocked corner of an in-layer diagonal refuses it even with corner cutting.
    zone = np.zeros((2, 2, 1), dtype=bool)
    zone[0, 1, 0] = True
    flat = QualityVolume.from_outage(np.zeros((2, 2, 1), dtype=bool), RES, [60.0]).with_blocked(zone)
    t = skyroute.plan(flat, (0, 0, 0), (1, 1, 0), corner_cutting=True)
    assert t.cells.tolist() == [[0, 0, 0], [1, 0, 0], [1, 1, 0]]


def test_a_map_planned_as_its_one_layer_volume_keeps_out_of_blocked_cells():
    # A handover cost sends a map to the volume search: the blocked cells come along.
    rng = np.random.default_rng(4)
    outage = rng.random((8, 8)) < 0.3
    serving = rng.integers(0, 3, (8, 8))
    zone = np.zeros((8, 8), dtype=bool)
    zone[3, :7] = True
    outage[0, 0] = outage[7, 0] = False
    qm = skyroute.QualityMap.from_outage(outage).with_serving_cells(serving).with_blocked(zone, name="z", kind="zone")
    t = skyroute.plan(qm, (0, 0), (7, 0), alpha=2.0, handover_cost=5.0)
    assert not zone[tuple(t.cells.T)].any() and (t.cells[:, 1] == 7).any()
    edges = volume_edges(
        outage[:, :, None], serving[:, :, None], np.array([0.0]), 10.0, 2.0, 0.0, 0.0, 5.0, "column", True,
        blocked=zone[:, :, None],
    )  # fmt: skip
    ref = volume_field(
        outage[:, :, None], serving[:, :, None], np.array([0.0]), 10.0, (0, 0, 0), 2.0, 0.0, 0.0, 5.0, "column",
        True, blocked=zone[:, :, None],
    )  # fmt: skip
    assert t.cost == pytest.approx(ref[7, 0, 0], rel=1e-9)
    at = {(u[:2], v[:2]): cost for u, v, _, cost, _ in edges}
    _check_path(t.cells, (0, 0), (7, 0), t.cost, at, zone)

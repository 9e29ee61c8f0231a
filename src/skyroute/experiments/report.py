"""The side-by-side report of the paper's study, written from a `Study` (nothing typed in)."""

from __future__ import annotations

import math
from itertools import pairwise

from ..config import SAME_METRIC_RTOL, TREND_SLACK
from ..radio import describe
from . import paper_values as paper
from .reproduce import Study
from .sweep import select
from .windows import LENGTH_TOLERANCE

_CHOICES = [
    (
        "antenna",
        'Table 1\'s "3GPP extended antenna model": the pattern of Gunnarsson et al. (IEEE VTC 2008-Fall), the '
        "3GPP horizontal cut extended with a vertical one and the two added with no cap, with the values of a "
        "Kathrein 742215 panel (18 dBi, 65 / 6.2 degrees, 30 dB front-to-back, -18 dB side lobes, 6 degrees "
        "electrical tilt) as open implementations that cite the paper use.",
    ),
    ("interference load", "Full: every other cell transmits at full power, as the paper states no other."),
    ("UAV receiver", "Noise figure 9 dB and an omnidirectional 0 dBi antenna (TR 36.777 UAV assumptions)."),
    (
        "propagation",
        "UMa-AV of TR 36.777 Annex B, LOS on every link (the paper's assumption, and Table B-1's "
        "P_LOS = 1 above 100 m), no shadow fading (not mentioned by the paper).",
    ),
]


def _fmt(v, digits=1, unit=""):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:.{digits}f}{unit}"


def _alpha(a):
    return "inf" if math.isinf(a) else f"{a:g}"


class _Lookup:
    def __init__(self, runs):
        self.runs = runs

    def t(self, pair, model, algorithm, alpha):
        found = select(self.runs, pair=pair, model=model, algorithm=algorithm, alpha=alpha)
        return found[0].trajectory if found else None

    def curve(self, pair, model, algorithm, metric):
        rs = sorted(
            (r for r in select(self.runs, pair=pair, model=model, algorithm=algorithm) if r.trajectory is not None),
            key=lambda r: r.alpha,
        )
        return [(r.alpha, getattr(r.trajectory, metric)) for r in rs]


def tradeoff(look, pair, model, algorithm, alpha):
    """Length increase (%) and QOR improvement at `alpha` against alpha = 1.

    The QOR improvement is read as ``QOR(1) / QOR(alpha) - 1`` (see the report).
    """
    base, t = look.t(pair, model, algorithm, 1.0), look.t(pair, model, algorithm, alpha)
    if base is None or t is None:
        return math.nan, math.nan, math.nan
    length = 100 * (t.length_m / base.length_m - 1)
    ratio = math.inf if t.qor_pct == 0 else 100 * (base.qor_pct / t.qor_pct - 1)
    reduction = 100 * (1 - t.qor_pct / base.qor_pct) if base.qor_pct else math.nan
    return length, ratio, reduction


def saturation_alpha(look, pair, model, algorithm, share=0.9):
    """Smallest finite alpha at which the length has gone `share` of the way to the detour's."""
    curve = look.curve(pair, model, algorithm, "length_m")
    if not curve:
        return math.nan
    l1 = curve[0][1]
    linf = [v for a, v in curve if math.isinf(a)]
    if not linf or linf[0] <= l1:
        return math.nan
    goal = l1 + share * (linf[0] - l1)
    for a, v in curve:
        if math.isfinite(a) and v >= goal - TREND_SLACK:
            return a
    return math.inf


def _trends(look, pairs, metric):
    """(pair, algorithm, values along alpha, rises, falls) for the paper model."""
    for p in pairs:
        for a in ("dijkstra", "astar"):
            values = [v for _, v in look.curve(p, "paper", a, metric)]
            yield (p, a, values, *_steps(values))


def _steps(values):
    ups = sum(1 for a, b in pairwise(values) if b > a + TREND_SLACK)
    downs = sum(1 for a, b in pairwise(values) if b < a - TREND_SLACK)
    return ups, downs


def _verdict(ours, theirs):
    if ours is None or math.isnan(ours):
        return "not reproduced (no value)"
    if math.isinf(ours):
        return "not reproduced: our QOR reaches 0, the ratio is unbounded"
    ok = abs(ours - theirs) <= 0.25 * abs(theirs)
    return "reproduced (within 25 %)" if ok else "not reproduced: our map's holes are not the paper's"


def render_report(study: Study) -> str:
    """The whole report, section by section, as Markdown."""
    look = _Lookup(study.runs)
    sections = [
        _intro(study),
        _findings(study),
        _scenario_section(study),
        _pairs_section(study),
        _numbers_section(study, look),
        ["", "## The paper's qualitative claims", "", "| claim | what this run shows | verdict |", "|---|---|---|"]
        + _claims(look, study),
        ["", "## Paper model and additive model", ""] + _model_comparison(look, study),
        _other_readings(study),
        _checks_section(study),
    ]
    return "\n".join(line for section in sections for line in section) + "\n"


def _intro(study: Study) -> list[str]:
    return [
        "# skyroute reproduce: Quality-aware trajectory planning of cellular-connected UAVs",
        "",
        "Everything below was computed by this run (`skyroute reproduce`); the paper's numbers come from its",
        "section 5. Paths are planned on the quality map of the focus area with the paper's modified Dijkstra",
        "and A* (`model = paper`, eqs. 10-13) and, beside them, with skyroute's exact additive trade-off",
        "(`model = additive`: the optimum of L + (alpha - 1) L_out).",
    ]


def _findings(study: Study) -> list[str]:
    lines = [
        "",
        "## Readings of the paper's scenario",
        "",
        "Table 1 fixes every radio parameter but two: whether the 19-site network wraps around, and where the",
        "61 x 61 focus area lies in it (the paper's Fig. 1 shows a rectangle, position not given). Each reading",
        "below makes those choices one way; in each, every focus-area window of the searched region (every",
        "100 m) was searched for pairs like the paper's (see *Source-destination pairs*). The main result is "
        f"**{study.main.reading.name}**, {study.chosen_by}.",
        "",
        "| reading | outage share of the region | served regions (largest: cells, extent) | windows with pairs "
        "| best window: origin, outage share | score |",
        "|---|---|---|---|---|---|",
    ]
    for r in study.readings:
        reg = r.regions
        best = (
            "none"
            if r.focus is None
            else f"({r.focus.origin_m[0]:g}, {r.focus.origin_m[1]:g}) m, " + (f"{100 * r.focus.outage_share:.1f} %")
        )
        score = "n/a" if r.focus is None else f"{r.focus.score:.1f}"
        name = f"**{r.reading.name}**" if r is study.main else r.reading.name
        lines.append(
            f"| {name}: {r.reading.title} | {100 * r.region_share:.1f} % | {reg.count} ({reg.largest_cells} cells, "
            f"{reg.largest_extent_m:.0f} m) | {r.windows} of {r.searched} | {best} | {score} |"
        )
    lines.append("")
    for r in study.readings:
        lines.append(f"- **{r.reading.name}**: {r.reading.why} " + _pairs_verdict(r))
    lines += [
        "",
        "The paper's maps (Figs. 2-3) show about 40-50 % outage, which the 41-51 % QOR of its straight paths "
        "confirms. The score is the distance, in percentage points, of the pairs' shortest-path QOR and detour "
        "lengthening from the paper's, summed over both pairs.",
        "",
        f"The best windows of {study.main.reading.name}, by score (the first is the focus area):",
        "",
        "| window origin (m) | outage share | pair1: QOR %, detour +% | pair2: QOR %, detour +% | score |",
        "|---|---|---|---|---|",
    ]
    for w in study.main.top:
        notes = [f"{note.qor_pct:.1f}, {note.detour_pct:.1f}" for _, note in w.pairs]
        lines.append(
            f"| ({w.origin_m[0]:g}, {w.origin_m[1]:g}) | {100 * w.outage_share:.1f} % | {notes[0]} | {notes[1]} "
            f"| {w.score:.1f} |"
        )
    ref = [f"{paper.PAIRS[n].qor_shortest_pct['dijkstra']:g}, {paper.PAIRS[n].detour_pct:g}" for n in paper.PAIRS]
    lines.append(f"| the paper | 40-50 % | {ref[0]} | {ref[1]} | 0 |")
    return lines


def _pairs_verdict(r) -> str:
    need = (1 - LENGTH_TOLERANCE) * paper.PAIRS["pair1"].shortest_m
    if r.focus is not None:
        return (
            f"Pairs like the paper's exist in {r.windows} of {r.searched} windows; the best window is "
            f"{100 * r.focus.outage_share:.1f} % in outage."
        )
    if r.regions.largest_extent_m < need:
        return (
            f"**No window holds pairs like the paper's**: the outage cells enclose every served region, the largest "
            f"of which has {r.regions.largest_cells} cells and spans {r.regions.largest_extent_m:.0f} m (octile "
            f"extent), so no outage-free path joins two cells {paper.PAIRS['pair1'].shortest_m:g} m apart."
        )
    return f"**No window holds pairs like the paper's** among the {r.searched} searched."


def _scenario_section(study: Study) -> list[str]:
    s = study.scenario
    lines = ["", "## Scenario", "", "Choices the paper leaves open:", ""]
    lines += [f"- **{k}**: {v}" for k, v in _CHOICES]
    ox, oy = s.area.origin_m
    lines += [
        f"- **wrap-around and focus area** ({study.main.reading.name}): {study.main.reading.why} "
        f"The focus area is 61 x 61 cells of {s.area.resolution_m:g} m from ({ox:g}, {oy:g}) m, the window whose "
        "pairs come nearest the paper's.",
        "",
    ]
    lines += ["| parameter | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in describe(s)]
    return lines


def _pairs_section(study: Study) -> list[str]:
    lines = [
        "",
        "## Source-destination pairs",
        "",
        "The paper does not give its pairs. In each window, pairs are drawn from random served sources (seeded)",
        "so that the alpha = 1 length is within 2 % of the paper's, the straight path crosses holes, and an",
        "outage-free path (alpha = inf) exists; among them the pair whose shortest-path QOR (modified Dijkstra)",
        "and detour lengthening are nearest the paper's is taken. Those two numbers are therefore **selection",
        "criteria**, and no evidence either way; so is the detour length that follows.",
        "",
        "| pair | source (i, j) | destination (i, j) | source (x, y) m | destination (x, y) m | candidates checked |",
        "|---|---|---|---|---|---|",
    ]
    for p in study.pairs:
        sx, sy = study.qm.center_of(*p.source)
        dx, dy = study.qm.center_of(*p.destination)
        lines.append(
            f"| {p.name} | {p.source} | {p.destination} | ({sx:g}, {sy:g}) | ({dx:g}, {dy:g}) | "
            f"{study.pair_notes[p.name].candidates} |"
        )
    return lines


def _numbers_section(study: Study, look: _Lookup) -> list[str]:
    lines = [
        "",
        "## The paper's numbers beside ours",
        "",
        '"QOR is improved by 90.2 %" is ambiguous. A relative reduction of QOR cannot exceed 100 %, yet the '
        "paper reports 122 % and 134 %; and QOR itself stays below 51 %, so percentage points are out too. "
        "The one reading under which all four numbers are possible is the ratio "
        "**QOR(alpha = 1) / QOR(alpha) - 1**, used below; the relative reduction 1 - QOR(alpha) / QOR(1) is "
        "given beside it.",
        "",
        "| pair | quantity | paper | ours, paper model | ours, additive model | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for p in study.pairs:
        for label, theirs, ours_paper, ours_additive, verdict in _number_rows(look, p.name):
            lines.append(f"| {p.name} | {label} | {theirs} | {ours_paper} | {ours_additive} | {verdict} |")
    return lines


def _number_rows(look: _Lookup, pair: str):
    """(quantity, paper's value, ours in the paper model, ours in the additive model, verdict) of one pair."""
    ref = paper.PAIRS[pair]
    rows = []
    for m in ("paper", "additive"):
        shortest, detour = look.t(pair, m, "dijkstra", 1.0), look.t(pair, m, "dijkstra", math.inf)
        rows.append(
            (
                shortest.length_m,
                detour.length_m if detour else math.nan,
                100 * (detour.length_m / shortest.length_m - 1) if detour else math.nan,
                shortest.qor_pct,
                look.t(pair, m, "astar", 1.0).qor_pct,
            )
        )
    quantities = (
        ("shortest length, Dijkstra (m)", ref.shortest_m, "chosen within 2 %"),
        ("detour length, alpha = inf (m)", ref.detour_m, "follows from the two chosen numbers"),
        ("detour lengthening (%)", ref.detour_pct, "selection criterion, no evidence"),
        (
            "QOR of the shortest path, Dijkstra (%)",
            ref.qor_shortest_pct["dijkstra"],
            "selection criterion, no evidence",
        ),
        ("QOR of the shortest path, A* (%)", ref.qor_shortest_pct["astar"], None),
    )
    for (label, theirs, verdict), ours_paper, ours_additive in zip(quantities, *rows, strict=True):
        yield label, f"{theirs:g}", _fmt(ours_paper), _fmt(ours_additive), verdict or _verdict(ours_paper, theirs)
    for (algorithm, alpha), (l_pct, q_pct) in ref.tradeoffs.items():
        name = "Dijkstra" if algorithm == "dijkstra" else "A*"
        res = {m: tradeoff(look, pair, m, algorithm, alpha) for m in ("paper", "additive")}
        yield (
            f"{name}, alpha = {alpha:g}: length increase (%)",
            f"{l_pct:g}",
            _fmt(res["paper"][0], 2),
            _fmt(res["additive"][0], 2),
            _verdict(res["paper"][0], l_pct),
        )
        yield (
            f"{name}, alpha = {alpha:g}: QOR improvement, ratio reading (%)",
            f"{q_pct:g}",
            f"{_fmt(res['paper'][1])} (reduction {_fmt(res['paper'][2])})",
            f"{_fmt(res['additive'][1])} (reduction {_fmt(res['additive'][2])})",
            _verdict(res["paper"][1], q_pct),
        )


def _other_readings(study: Study) -> list[str]:
    others = [r for r in study.readings if r is not study.main]
    lines = ["", "## The other readings, side by side", ""]
    for r in others:
        lines += [f"### {r.reading.name}: {r.reading.title}", "", _pairs_verdict(r), ""]
        if r.focus is None:
            continue
        look = _Lookup(r.runs)
        ox, oy = r.focus.origin_m
        lines += [
            f"Focus area from ({ox:g}, {oy:g}) m, {100 * r.focus.outage_share:.1f} % in outage; pairs "
            + ", ".join(f"{p.name} {p.source} -> {p.destination}" for p in r.pairs)
            + (
                f"; {r.checks.trajectories} trajectories re-evaluated, "
                + ("all valid." if not r.checks.problems else "PROBLEMS: " + "; ".join(r.checks.problems))
                if r.checks
                else ""
            ),
            "",
            "| reading, pair | quantity | paper | ours, paper model | ours, additive model | verdict |",
            "|---|---|---|---|---|---|",
        ]
        for p in r.pairs:
            for label, theirs, ours_paper, ours_additive, verdict in _number_rows(look, p.name):
                lines.append(
                    f"| {r.reading.name}, {p.name} | {label} | {theirs} | {ours_paper} | {ours_additive} | {verdict} |"
                )
        lines.append("")
    return lines


def _checks_section(study: Study) -> list[str]:
    checks = study.checks
    lines = [
        "",
        "## Checks",
        "",
        f"- {checks.trajectories} trajectories planned; each one re-evaluated with `skyroute.evaluate`: "
        + (
            "all connected, inside the map, with the same metrics, and none enters outage at alpha = inf."
            if not checks.problems
            else "PROBLEMS: " + "; ".join(checks.problems)
        ),
        f"- Alphas: `{_alpha_grid(study)}`.",
        f"- Run time: {study.seconds:.1f} s.",
        "",
        "## Files",
        "",
    ]
    lines += [f"- `{f}`" for f in study.files]
    return lines


def _alpha_grid(study):
    return ", ".join(_alpha(a) for a in sorted({r.alpha for r in study.runs}))


def _claims(look, study):
    rows = []
    pairs = [p.name for p in study.pairs]
    sat = {(p, a): saturation_alpha(look, p, "paper", a) for p in pairs for a in ("dijkstra", "astar")}
    more = all(sat[(p, "dijkstra")] < sat[(p, "astar")] for p in pairs)
    text = "; ".join(
        f"{p}: length 90 % of the way to the detour at alpha = {_fmt(sat[(p, 'dijkstra')], 2)} "
        f"(Dijkstra) and {_fmt(sat[(p, 'astar')], 2)} (A*)"
        for p in pairs
    )
    rows.append(
        f"| The modified Dijkstra is more sensitive to alpha than the modified A* | {text} | "
        f"{'reproduced' if more else 'not reproduced: A* saturates as early or earlier here'} |"
    )
    paper_sat = "; ".join(
        f"{p}: paper {paper.PAIRS[p].dijkstra_saturation_alpha:g}, ours {_fmt(sat[(p, 'dijkstra')], 2)}" for p in pairs
    )
    close = all(
        abs(sat[(p, "dijkstra")] - paper.PAIRS[p].dijkstra_saturation_alpha)
        <= 0.25 * paper.PAIRS[p].dijkstra_saturation_alpha
        for p in pairs
    )
    rows.append(
        f"| Dijkstra's length almost reaches its maximum at alpha = 1.4 (pair 1) and 2.5 (pair 2) | {paper_sat} | "
        f"{'reproduced (within 25 %)' if close else 'not reproduced: the alpha depends on the map holes'} |"
    )
    trend, falls = [], True
    for p, a, values, ups, downs in _trends(look, pairs, "qor_pct"):
        falls &= values[-1] <= values[0] and downs >= ups
        trend.append(f"{p} {a}: {values[0]:.1f} % -> {values[-1]:.1f} %, {downs} falls, {ups} rises")
    rows.append(
        f"| QOR generally falls as alpha rises | {'; '.join(trend)} | {'reproduced' if falls else 'not reproduced'} |"
    )
    qod, nonmono = [], False
    for p, a, _, ups, downs in _trends(look, pairs, "max_qod"):
        nonmono |= ups > 0
        qod.append(f"{p} {a}: {ups} rises, {downs} falls")
    rows.append(
        f"| Max QOD is not monotonic in alpha (it may rise as alpha grows) | {'; '.join(qod)} | "
        f"{'reproduced' if nonmono else 'not reproduced: max QOD never rises with alpha here'} |"
    )
    same = []
    differ = True
    for p in pairs:
        d, a = look.t(p, "paper", "dijkstra", 1.0), look.t(p, "paper", "astar", 1.0)
        equal_len = math.isclose(d.length_m, a.length_m, rel_tol=SAME_METRIC_RTOL)
        diff_path = d.cells.shape != a.cells.shape or (d.cells != a.cells).any()
        differ &= equal_len and diff_path
        same.append(
            f"{p}: lengths {d.length_m:.1f} / {a.length_m:.1f} m, "
            f"{'different' if diff_path else 'the same'} cells, QOR {d.qor_pct:.1f} / {a.qor_pct:.1f} %"
        )
    rows.append(
        f"| At alpha = 1 A* finds a path as short as Dijkstra's but different, hence another QOR | "
        f"{'; '.join(same)} | {'reproduced' if differ else 'not reproduced: the two shortest paths coincide here'} |"
    )
    return rows


def _model_comparison(look, study):
    lines = [
        "The paper model biases the search order, not the cost: its paths are valid but optimise no fixed",
        "objective. The additive model returns, for each alpha, the path of least L + (alpha - 1) L_out, so",
        "its curves are monotone: length never falls and outage never rises as alpha grows.",
        "",
        "| pair | algorithm | alpha | paper model: length m / QOR % / max QOD s "
        "| additive model: length m / QOR % / max QOD s |",
        "|---|---|---|---|---|",
    ]
    for p in study.pairs:
        for a in ("dijkstra", "astar"):
            for alpha in paper.FIGURE_ALPHAS:
                cells = []
                for m in ("paper", "additive"):
                    t = look.t(p.name, m, a, alpha)
                    cells.append("no path" if t is None else f"{t.length_m:.1f} / {t.qor_pct:.1f} / {t.max_qod_s:.1f}")
                lines.append(f"| {p.name} | {a} | {_alpha(alpha)} | {cells[0]} | {cells[1]} |")
    mono = True
    for p in study.pairs:
        for a in ("dijkstra", "astar"):
            lengths = [v for _, v in look.curve(p.name, "additive", a, "length_m")]
            outage = [v for _, v in look.curve(p.name, "additive", a, "outage_m")]
            mono &= all(y >= x - TREND_SLACK for x, y in pairwise(lengths))
            mono &= all(y <= x + TREND_SLACK for x, y in pairwise(outage))
    lines += [
        "",
        f"Additive model monotone in alpha on every pair and algorithm of this run: **{'yes' if mono else 'no'}**.",
    ]
    return lines

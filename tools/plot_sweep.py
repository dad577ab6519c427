#!/usr/bin/python3
"""Figures of the PSO parameter compromise study (an etdmpc.sweep-summary/1 file, written by
`etdmpc sweep` or `etdmpc merge` beside the cells file as .summary.json; docs/sweep-format.md).

The paper chooses the PSO's population size M and iteration number NIT as "a compromise" between
solution quality and convergence time (Section IV) without measuring it; the sweep measures it
and these figures show it:

  pareto     quality against time: every cell (M, NIT, w, c1, c2) as a point, x = median solve
             seconds (log), y = median gap (log; the summary's "gap": normalised
             (f - f_best)/(f_start - f_best), or relative), labelled MxNIT; the
             summary's Pareto front joined; the gap tolerance as a line; the compromise (and the
             library-only compromise when it differs) marked and named. Filled points met the
             closed-loop thresholds (median centroid and pairwise errors after 40 s), hollow ones
             did not, grey ones had no closed-loop part.
  heatmaps   over M x NIT: median gap, median solve seconds and, when the study flew the closed
             loop, the median centroid and pairwise errors after 40 s (cells above the
             threshold hatched); one figure per (w, c1, c2) combination.

A summary of named loops (its "loops": several closed loops, each judged by its median and worst
errors over the seeds against its own thresholds) draws every loop: the pareto figure gains a
second panel, each loop's largest error-to-threshold ratio against solve time (at most 1: the
loop holds), each cell's label counts the loops it holds, and every loop's compromise is starred
and named; the heat maps show, per loop, that ratio. The paper's M = 40, NIT = 100 (the
summary's "paper_cell") is marked with a diamond in both figures.

A gap <= 0 (at or below the best known cost) is drawn at the bottom of the log axis with a 'v'
marker; a cell without a usable gap (every run infeasible) at the top with an 'x'.

Files: OUT/PREFIX_pareto.FORMAT and OUT/PREFIX_heatmaps.FORMAT, or, with several (w, c1, c2)
combinations, OUT/PREFIX_heatmaps_w<w>_c1-<c1>_c2-<c2>.FORMAT each. PREFIX defaults to the
study's name. Exit code 2 with a one-line error on bad input; nothing is written then.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

np = pc.numpy_module()

SCHEMA = "etdmpc.sweep-summary/1"
COMBO_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"]


# A named loop's errors, each judged against its threshold (bench/sweep_summary.cpp).
JUDGED = (("median_centroid_error_m", "centroid_m"), ("median_pairwise_error_m", "pairwise_m"),
          ("worst_centroid_error_m", "centroid_m"), ("worst_pairwise_error_m", "pairwise_m"))
LOOP_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                "#7f7f7f", "#bcbd22", "#17becf"]


class Cell:
    def __init__(self, c, where, thresholds, normalised=False, loops=None):
        self.id = pc.field(c, "cell", where, int)
        s = pc.field(c, "settings", where, dict)
        w = where + ".settings"
        self.m = pc.field(s, "particles", w, int)
        self.nit = pc.field(s, "iterations", w, int)
        self.combo = tuple(pc.number(s, k, w) for k in ("inertia", "cognitive", "social"))
        self.evaluations = pc.field(c, "evaluations_per_solve", where, int)
        lib = pc.field(c, "library", where, (dict, type(None)))
        self.gap = self.p90 = self.seconds = None
        self.has_library = lib is not None
        if lib is not None:
            # The summary's measure: the normalised gap, or the relative one (older summaries).
            key = "normalised_gap" if normalised else "gap"
            self.gap = pc.number(lib, "median_" + key, where + ".library", allow_null=True)
            self.p90 = pc.number(lib, "p90_" + key, where + ".library", allow_null=True)
            self.seconds = pc.number(lib, "median_seconds", where + ".library")
        self.ratios = None  # named loops: each loop's largest error / threshold
        if loops is not None:
            parts = pc.field(c, "closed_loops", where, list)
            if len(parts) != len(loops):
                raise pc.BadInput(f"{where}.closed_loops: {len(parts)} loops, the summary "
                                  f"has {len(loops)}")
            self.ratios = []
            for k, (part, loop) in enumerate(zip(parts, loops)):
                w = f"{where}.closed_loops[{k}]"
                if not isinstance(part, dict):
                    raise pc.BadInput(f"{w}: expected an object")
                self.ratios.append(max(pc.number(part, e, w) / loop["thresholds"][t]
                                       for e, t in JUDGED))
        loop = pc.field(c, "closed_loop", where, (dict, type(None)))
        self.loop = None
        if loop is not None:
            w = where + ".closed_loop"
            self.loop = {k: pc.number(loop, k, w) for k in (
                "median_solves", "median_centroid_error_m", "median_pairwise_error_m",
                "median_solver_seconds", "within_thresholds")}
            # The compromise's criterion (bench/sweep.cpp): median errors within the thresholds.
            self.loop["ok"] = (self.loop["median_centroid_error_m"] <= thresholds[0]
                               and self.loop["median_pairwise_error_m"] <= thresholds[1])

    def held(self):
        """How many named loops the cell holds."""
        return sum(r <= 1.0 for r in self.ratios)

    def name(self):
        held = f" ({self.held()}/{len(self.ratios)})" if self.ratios is not None else ""
        return f"{self.m}×{self.nit}{held}"

    def long_name(self, several_combos):
        combo = f", w={self.combo[0]:g}, c1={self.combo[1]:g}, c2={self.combo[2]:g}"
        return f"M={self.m}, NIT={self.nit}" + (combo if several_combos else "")


def read_summary(path):
    s = pc.load_json(path)
    if not isinstance(s, dict) or s.get("schema") != SCHEMA:
        schema = s.get("schema") if isinstance(s, dict) else None
        raise pc.BadInput(f"{path}: not an {SCHEMA} file (schema: "
                          f"{schema if schema is not None else 'none'})")
    name = pc.field(s, "name", path, str)
    tolerance = pc.number(s, "gap_tolerance", path)
    loops = read_loops(s, path) if "loops" in s else None
    if loops is None:
        th = pc.field(s, "thresholds", path, dict)
        thresholds = (pc.number(th, "centroid_m", path + ".thresholds"),
                      pc.number(th, "pairwise_m", path + ".thresholds"))
    else:
        thresholds = None
    cells_json = pc.field(s, "cells", path, list)
    if not cells_json:
        raise pc.BadInput(f"{path}.cells: empty; nothing to plot")
    measure = s.get("gap", "relative")
    if measure not in ("relative", "normalised"):
        raise pc.BadInput(f"{path}.gap: expected \"normalised\" or \"relative\", got {measure!r}")
    normalised = measure == "normalised"
    cells = [Cell(c, f"{path}.cells[{k}]", thresholds, normalised, loops)
             for k, c in enumerate(cells_json)]
    by_id = {c.id: c for c in cells}
    if len(by_id) != len(cells):
        raise pc.BadInput(f"{path}.cells: a cell id is listed twice")
    front = pc.field(s, "pareto_front", path, list)
    for k, cid in enumerate(front):
        if cid not in by_id:
            raise pc.BadInput(f"{path}.pareto_front[{k}]: no cell {cid}")
    compromise = {}
    for key in ("compromise", "compromise_library_only"):
        if key not in s and key == "compromise_library_only":
            continue
        cid = pc.field(s, key, path, (int, type(None)))
        if cid is not None and cid not in by_id:
            raise pc.BadInput(f"{path}.{key}: no cell {cid}")
        compromise[key] = by_id.get(cid) if cid is not None else None
    paper = s.get("paper_cell")
    if paper is not None and paper not in by_id:
        raise pc.BadInput(f"{path}.paper_cell: no cell {paper}")
    for k, loop in enumerate(loops or []):
        cid = loop["compromise"]
        if cid is not None and cid not in by_id:
            raise pc.BadInput(f"{path}.loops[{k}].compromise: no cell {cid}")
        loop["compromise"] = by_id.get(cid)
    return {"name": name, "tolerance": tolerance, "thresholds": thresholds, "cells": cells,
            "normalised": normalised, "loops": loops, "paper": by_id.get(paper),
            "front": [by_id[c] for c in front], "compromise": compromise.get("compromise"),
            "compromise_library": compromise.get("compromise_library_only"),
            "missing": s.get("missing_cells") or []}


def read_loops(s, path):
    """A named-loop summary's loops: name, label, thresholds and compromise (a cell id)."""
    loops = []
    for k, loop in enumerate(pc.field(s, "loops", path, list)):
        w = f"{path}.loops[{k}]"
        if not isinstance(loop, dict):
            raise pc.BadInput(f"{w}: expected an object")
        th = pc.field(loop, "thresholds", w, dict)
        thresholds = {t: pc.number(th, t, w + ".thresholds") for t in ("centroid_m", "pairwise_m")}
        if min(thresholds.values()) <= 0:
            raise pc.BadInput(f"{w}.thresholds: expected distances > 0 m")
        loops.append({"name": pc.field(loop, "name", w, str),
                      "label": pc.field(loop, "label", w, str), "thresholds": thresholds,
                      "compromise": pc.field(loop, "compromise", w, (int, type(None)))})
    if not loops:
        raise pc.BadInput(f"{path}.loops: empty")
    return loops


def combos_of(cells):
    return sorted({c.combo for c in cells})


def combo_text(combo):
    return f"w = {combo[0]:g}, c1 = {combo[1]:g}, c2 = {combo[2]:g}"


def figure_pareto(plt, study):
    if study["loops"] is not None:
        return figure_pareto_loops(plt, study)
    from matplotlib.lines import Line2D
    cells = [c for c in study["cells"] if c.has_library]
    combos = combos_of(study["cells"])
    several = len(combos) > 1
    positive = [c.gap for c in cells if c.gap is not None and c.gap > 0]
    positive.append(study["tolerance"])
    # Room below / above the measured gaps only where 'v' (gap <= 0) or 'x' (none) points go.
    floor = min(positive) / (3.0 if any(c.gap is not None and c.gap <= 0 for c in cells) else 1.0)
    ceiling = max(positive) * (3.0 if any(c.gap is None for c in cells) else 1.0)

    def y_of(c):
        if c.gap is None:
            return ceiling
        return c.gap if c.gap > 0 else floor

    fig, ax = plt.subplots(figsize=(11.0, 7.0))
    front = [c for c in study["front"] if c.has_library]
    ax.plot([c.seconds for c in front], [y_of(c) for c in front], color="black", linewidth=1.2,
            zorder=2, label="Pareto front (time, gap)")
    for c in cells:
        colour = COMBO_COLOURS[combos.index(c.combo) % len(COMBO_COLOURS)]
        marker = "o" if c.gap is not None and c.gap > 0 else ("v" if c.gap is not None else "x")
        if c.loop is None:
            face = "#bbbbbb"
        else:
            face = colour if c.loop["ok"] else "white"
        ax.plot([c.seconds], [y_of(c)], linestyle="", marker=marker, markersize=7,
                markerfacecolor=face, markeredgecolor=colour, markeredgewidth=1.3, zorder=3)
        # Labels of different (w, c1, c2) combinations on different sides: their points are
        # often close together.
        k = combos.index(c.combo)
        ax.annotate(c.name(), (c.seconds, y_of(c)), textcoords="offset points",
                    xytext=[(5, 3), (5, -9), (-5, 3), (-5, -9)][k % 4],
                    ha="left" if k % 4 < 2 else "right", fontsize=7, color=colour)
    ax.axhline(study["tolerance"], color="#b22222", linestyle="--", linewidth=1.0,
               label=f"gap tolerance {study['tolerance']:g}")
    for key, cell, marker, face in (("compromise", study["compromise"], "*", "#ffd700"),
                                    ("library-only compromise", study["compromise_library"], "*",
                                     "none")):
        if cell is None or not cell.has_library:
            continue
        if key != "compromise" and cell is study["compromise"]:
            continue
        ax.scatter([cell.seconds], [y_of(cell)], s=380, marker=marker, facecolors=face,
                   edgecolors="black", linewidths=1.2, zorder=4)
        ax.annotate(f"{key}: {cell.long_name(several)}\n({cell.evaluations} evaluations per solve)",
                    (cell.seconds, y_of(cell)), textcoords="offset points", xytext=(14, -22),
                    fontsize=8, arrowprops={"arrowstyle": "-", "color": "#555555"},
                    bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "#aaaaaa"})
    if study["paper"] is not None and study["paper"].has_library:
        mark_paper(ax, study["paper"], y_of(study["paper"]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(floor / 1.6, ceiling * 1.6)
    ax.set_xlabel("median solve time per FHOCP (s)")
    ax.set_ylabel("median normalised gap, (f − f_best)/(f_start − f_best)" if study["normalised"]
                  else "median gap to the best known cost, (f − f_best)/|f_best|")
    th = study["thresholds"]
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], marker="o", linestyle="", markerfacecolor="#555555", color="#555555",
               label=f"closed loop within thresholds ({th[0]:g} m, {th[1]:g} m)"),
        Line2D([], [], marker="o", linestyle="", markerfacecolor="white", color="#555555",
               label="closed loop outside the thresholds"),
        Line2D([], [], marker="o", linestyle="", markerfacecolor="#bbbbbb", color="#555555",
               label="no closed-loop part"),
        Line2D([], [], marker="*", linestyle="", markersize=14, markerfacecolor="#ffd700",
               color="black", label="compromise"),
    ]
    if any(c.gap is not None and c.gap <= 0 for c in cells):
        handles.append(Line2D([], [], marker="v", linestyle="", color="#555555",
                              label="gap ≤ 0 (at or below best known)"))
    if any(c.gap is None for c in cells):
        handles.append(Line2D([], [], marker="x", linestyle="", color="#555555",
                              label="no usable gap (infeasible)"))
    if several:
        handles += [Line2D([], [], marker="s", linestyle="", color=COMBO_COLOURS[k % 6],
                           label=combo_text(combo)) for k, combo in enumerate(combos)]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    missing = f"; {len(study['missing'])} cells missing" if study["missing"] else ""
    compromise = study["compromise"]
    chosen = compromise.long_name(several) if compromise else "none meets the criteria"
    ax.set_title(f"PSO parameter compromise, quality against time: {study['name']} "
                 f"({len(study['cells'])} cells{missing})\ncompromise (fewest evaluations with "
                 f"median {'normalised ' if study['normalised'] else ''}gap ≤ "
                 f"{study['tolerance']:g} and closed-loop errors within "
                 f"{th[0]:g} m / {th[1]:g} m): {chosen}", loc="left")
    if not cells:
        ax.text(0.5, 0.5, "no cell has a library part", transform=ax.transAxes, ha="center")
    return fig


def mark_paper(ax, cell, y):
    """The paper's M = 40, NIT = 100: a diamond, wherever it lies."""
    ax.scatter([cell.seconds], [y], s=170, marker="D", facecolors="none", edgecolors="#b22222",
               linewidths=1.6, zorder=5)
    ax.annotate("paper's 40 × 100", (cell.seconds, y), textcoords="offset points",
                xytext=(-10, 12), ha="right", fontsize=8, color="#b22222")


def figure_pareto_loops(plt, study):
    """Named loops: the library's front (filled: the cell holds every loop) and, below, each
    loop's largest error-to-threshold ratio against solve time."""
    from matplotlib.lines import Line2D
    cells = sorted((c for c in study["cells"] if c.has_library), key=lambda c: c.seconds)
    loops = study["loops"]
    positive = [c.gap for c in cells if c.gap is not None and c.gap > 0] + [study["tolerance"]]
    floor = min(positive) / (3.0 if any(c.gap is not None and c.gap <= 0 for c in cells) else 1.0)
    ceiling = max(positive) * (3.0 if any(c.gap is None for c in cells) else 1.0)

    def y_of(c):
        return ceiling if c.gap is None else (c.gap if c.gap > 0 else floor)

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(12.0, 11.0), sharex=True,
                                      gridspec_kw={"height_ratios": [1.1, 1.0]})
    front = [c for c in study["front"] if c.has_library]
    top.plot([c.seconds for c in front], [y_of(c) for c in front], color="black",
             linewidth=1.2, zorder=2, label="Pareto front (time, gap)")
    for c in cells:
        every = c.held() == len(loops)
        marker = "o" if c.gap is not None and c.gap > 0 else ("v" if c.gap is not None else "x")
        top.plot([c.seconds], [y_of(c)], linestyle="", marker=marker, markersize=7,
                 markerfacecolor="#1f77b4" if every else "white", markeredgecolor="#1f77b4",
                 markeredgewidth=1.3, zorder=3)
        top.annotate(c.name(), (c.seconds, y_of(c)), textcoords="offset points", xytext=(5, 3),
                     fontsize=7, color="#1f77b4")
    top.axhline(study["tolerance"], color="#b22222", linestyle="--", linewidth=1.0,
                label=f"gap tolerance {study['tolerance']:g}")
    # Each loop's compromise, starred; the loops sharing a cell named together.
    chosen = {}
    for k, loop in enumerate(loops):
        if loop["compromise"] is not None:
            chosen.setdefault(loop["compromise"].id, (loop["compromise"], []))[1].append(k)
    for n, (cell, ks) in enumerate(chosen.values()):
        top.scatter([cell.seconds], [y_of(cell)], s=380, marker="*", facecolors="#ffd700",
                    edgecolors="black", linewidths=1.2, zorder=4)
        names = ", ".join(loops[k]["name"] for k in ks)
        top.annotate(f"compromise of {names}:\n{cell.long_name(False)} ({cell.evaluations} "
                     f"evaluations)", (cell.seconds, y_of(cell)), textcoords="offset points",
                     xytext=(14, -26 - 30 * n), fontsize=8,
                     arrowprops={"arrowstyle": "-", "color": "#555555"},
                     bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "#aaaaaa"})
    if study["paper"] is not None and study["paper"].has_library:
        mark_paper(top, study["paper"], y_of(study["paper"]))
    top.set_xscale("log")
    top.set_yscale("log")
    top.set_ylim(floor / 1.6, ceiling * 1.6)
    top.set_ylabel("median normalised gap, (f − f_best)/(f_start − f_best)" if study["normalised"]
                   else "median gap to the best known cost, (f − f_best)/|f_best|")
    handles, _ = top.get_legend_handles_labels()
    handles += [
        Line2D([], [], marker="o", linestyle="", markerfacecolor="#1f77b4", color="#1f77b4",
               label="holds every loop"),
        Line2D([], [], marker="o", linestyle="", markerfacecolor="white", color="#1f77b4",
               label="misses a loop (label: loops held)"),
        Line2D([], [], marker="*", linestyle="", markersize=14, markerfacecolor="#ffd700",
               color="black", label="a loop's compromise"),
        Line2D([], [], marker="D", linestyle="", markerfacecolor="none", color="#b22222",
               label="the paper's M = 40, NIT = 100"),
    ]
    top.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    missing = f"; {len(study['missing'])} cells missing" if study["missing"] else ""
    top.set_title(f"PSO parameter compromise, quality against time: {study['name']} "
                  f"({len(study['cells'])} cells, {len(loops)} closed loops{missing})\na loop's "
                  f"compromise: fewest evaluations with median "
                  f"{'normalised ' if study['normalised'] else ''}gap ≤ {study['tolerance']:g} "
                  f"and its errors, median and worst over the seeds, within its thresholds",
                  loc="left")
    front_ids = {c.id for c in front}
    for k, loop in enumerate(loops):
        colour = LOOP_COLOURS[k % len(LOOP_COLOURS)]
        bottom.plot([c.seconds for c in cells], [c.ratios[k] for c in cells], linestyle="",
                    marker="o", markersize=4, color=colour, alpha=0.45)
        on_front = [c for c in cells if c.id in front_ids]
        th = loop["thresholds"]
        bottom.plot([c.seconds for c in on_front], [c.ratios[k] for c in on_front], color=colour,
                    linewidth=1.4, marker="o", markersize=5,
                    label=f"{loop['name']} ({th['centroid_m']:g} m / {th['pairwise_m']:g} m)")
        if loop["compromise"] is not None:
            cell = loop["compromise"]
            bottom.scatter([cell.seconds], [cell.ratios[k]], s=260, marker="*",
                           facecolors="#ffd700", edgecolors=colour, linewidths=1.4, zorder=4)
        if study["paper"] is not None and study["paper"].has_library:
            bottom.scatter([study["paper"].seconds], [study["paper"].ratios[k]], s=110,
                           marker="D", facecolors="none", edgecolors="#b22222", linewidths=1.3,
                           zorder=5)
    bottom.axhline(1.0, color="#b22222", linestyle="--", linewidth=1.0,
                   label="threshold (≤ 1: the loop holds)")
    bottom.set_yscale("log")
    bottom.set_xlabel("median solve time per FHOCP (s)")
    bottom.set_ylabel("largest error / threshold (centre, pairwise; median, worst seed)")
    bottom.set_title("every loop against the same solve times (lines: the library's front)",
                     loc="left", fontsize=10)
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize=8)
    fig.tight_layout()
    return fig


def grid_of(cells, value):
    """(M values, NIT values, grid of values (NaN where none), grid of 'the cell exists')."""
    ms = sorted({c.m for c in cells})
    nits = sorted({c.nit for c in cells})
    grid = np.full((len(ms), len(nits)), np.nan)
    present = np.zeros(grid.shape, bool)
    for c in cells:
        present[ms.index(c.m), nits.index(c.nit)] = True
        v = value(c)
        if v is not None:
            grid[ms.index(c.m), nits.index(c.nit)] = v
    return ms, nits, grid, present


def heat_panel(plt, fig, ax, cells, value, title, log, fmt, unit, limit=None, highlight=None,
               none_text="none", highlight_colour="#ffd700"):
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.patches import Rectangle
    ms, nits, grid, present = grid_of(cells, value)
    finite = grid[np.isfinite(grid)]
    shown = grid.copy()
    if log:
        positive = finite[finite > 0]
        low = positive.min() if positive.size else 1e-12
        shown[np.isfinite(shown) & (shown <= 0)] = low
        high = positive.max() if positive.size else 1.0
        norm = LogNorm(vmin=low, vmax=max(high, low * 1.0001))
    else:
        norm = Normalize(vmin=finite.min() if finite.size else 0.0,
                         vmax=finite.max() if finite.size else 1.0)
    cmap = plt.get_cmap("viridis_r").copy()
    cmap.set_bad("#dddddd")
    image = ax.imshow(np.ma.masked_invalid(shown), origin="lower", cmap=cmap, norm=norm,
                      aspect="auto")
    fig.colorbar(image, ax=ax, fraction=0.046, pad=0.03).set_label(unit)
    for a, m in enumerate(ms):
        for b, nit in enumerate(nits):
            v = grid[a, b]
            text = fmt(v) if np.isfinite(v) else (none_text if present[a, b] else "not run")
            rgba = image.cmap(image.norm(shown[a, b])) if np.isfinite(v) else (1, 1, 1, 1)
            dark = 0.299 * rgba[0] + 0.587 * rgba[1] + 0.114 * rgba[2] < 0.5
            ax.text(b, a, text, ha="center", va="center", fontsize=8, fontweight="bold",
                    color="white" if dark else "black", zorder=3)
            if limit is not None and np.isfinite(v) and v > limit:
                # Light hatching, under the text: "fails the criterion" without hiding the value.
                ax.add_patch(Rectangle((b - 0.5, a - 0.5), 1, 1, fill=False, hatch="//",
                                       edgecolor=(0.9, 0.9, 0.9, 0.6) if dark
                                       else (0.2, 0.2, 0.2, 0.45), linewidth=0,
                                       zorder=2))
    if highlight is not None and highlight in cells:
        a, b = ms.index(highlight.m), nits.index(highlight.nit)
        ax.add_patch(Rectangle((b - 0.5, a - 0.5), 1, 1, fill=False, edgecolor=highlight_colour,
                               linewidth=3.0))
    ax.set_xticks(range(len(nits)))
    ax.set_xticklabels([str(n) for n in nits])
    ax.set_yticks(range(len(ms)))
    ax.set_yticklabels([str(m) for m in ms])
    ax.set_xlabel("iterations NIT")
    ax.set_ylabel("particles M")
    ax.set_title(title, fontsize=10, loc="left")
    ax.grid(False)


def gap_text(v):
    return "≤0" if v <= 0 else f"{v:.1e}"


def seconds_text(v):
    return f"{v * 1e3:.2g} ms" if v < 1 else f"{v:.2g} s"


def figure_heatmaps_loops(plt, study, combo, several):
    """Named loops: the library's gap and time, then each loop's largest error / threshold."""
    cells = [c for c in study["cells"] if c.combo == combo]
    loops = study["loops"]
    rows = 1 + (len(loops) + 1) // 2
    fig, axes = plt.subplots(rows, 2, figsize=(12.5, 4.3 * rows + 0.8), squeeze=False)
    tol = study["tolerance"]
    paper = study["paper"] if study["paper"] in cells else None
    heat_panel(plt, fig, axes[0][0], cells, lambda c: c.gap,
               f"median {'normalised gap' if study['normalised'] else 'gap to the best known cost'}"
               f" (hatched: above the tolerance {tol:g}; red: the paper's 40 × 100)",
               True, gap_text, "gap", limit=tol, highlight=paper, none_text="infeasible",
               highlight_colour="#b22222")
    heat_panel(plt, fig, axes[0][1], cells, lambda c: c.seconds,
               "median solve time per FHOCP", True, seconds_text, "s", highlight=paper,
               highlight_colour="#b22222")
    for k, loop in enumerate(loops):
        ax = axes[1 + k // 2][k % 2]
        th = loop["thresholds"]
        chosen = loop["compromise"]
        heat_panel(plt, fig, ax, cells, lambda c, k=k: c.ratios[k],
                   f"{loop['name']}: largest error / threshold ({th['centroid_m']:g} m, "
                   f"{th['pairwise_m']:g} m; hatched: > 1)\ncompromise (gold): "
                   f"{chosen.long_name(several) if chosen else 'none'}",
                   True, lambda v: f"{v:.2f}", "ratio", limit=1.0,
                   highlight=chosen if chosen in cells else None)
    if len(loops) % 2:
        axes[-1][1].axis("off")
    fig.suptitle(f"PSO parameter sweep {study['name']} over M × NIT, {combo_text(combo)}"
                 f"{' (one of several combinations)' if several else ''}: {len(loops)} loops",
                 x=0.01, ha="left", fontsize=11)
    fig.tight_layout()
    return fig


def figure_heatmaps(plt, study, combo, several):
    if study["loops"] is not None:
        return figure_heatmaps_loops(plt, study, combo, several)
    cells = [c for c in study["cells"] if c.combo == combo]
    with_loop = any(c.loop is not None for c in cells)
    rows = 2 if with_loop else 1
    fig, axes = plt.subplots(rows, 2, figsize=(12.5, 4.6 * rows + 0.8), squeeze=False)
    compromise = study["compromise"]
    tol = study["tolerance"]
    heat_panel(plt, fig, axes[0][0], cells, lambda c: c.gap,
               f"median {'normalised gap' if study['normalised'] else 'gap to the best known cost'}"
               f" (hatched: above the tolerance {tol:g})",
               True, gap_text, "gap", limit=tol, highlight=compromise, none_text="infeasible")
    heat_panel(plt, fig, axes[0][1], cells, lambda c: c.seconds,
               "median solve time per FHOCP", True, seconds_text, "s", highlight=compromise)
    if with_loop:
        th = study["thresholds"]
        heat_panel(plt, fig, axes[1][0], cells,
                   lambda c: c.loop["median_centroid_error_m"] if c.loop else None,
                   f"closed loop: median centroid error after 40 s, m (hatched: > {th[0]:g} m)",
                   False, lambda v: f"{v:.1f}", "m", limit=th[0], highlight=compromise,
                   none_text="no closed loop")
        heat_panel(plt, fig, axes[1][1], cells,
                   lambda c: c.loop["median_pairwise_error_m"] if c.loop else None,
                   f"closed loop: median pairwise error after 40 s, m (hatched: > {th[1]:g} m)",
                   False, lambda v: f"{v:.1f}", "m", limit=th[1], highlight=compromise,
                   none_text="no closed loop")
    chosen = (f"compromise (gold frame): {compromise.long_name(True)}" if compromise
              else "no cell meets the compromise's criteria")
    if compromise is not None and compromise.combo != combo:
        chosen += " (in another w, c1, c2 figure)"
    fig.suptitle(f"PSO parameter sweep {study['name']} over M × NIT, {combo_text(combo)}"
                 f"{' (one of several combinations)' if several else ''}\n{chosen}",
                 x=0.01, ha="left", fontsize=11)
    fig.tight_layout()
    return fig


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("summary", metavar="SUMMARY.json",
                        help="etdmpc.sweep-summary/1 file (results/sweep-<name>.summary.json)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for the figures (created if missing)")
    parser.add_argument("--prefix", metavar="NAME", help="file-name prefix (default: the "
                                                         "study's name)")
    parser.add_argument("--format", default="png", choices=["png", "pdf", "svg"],
                        help="image format (default png)")
    args = parser.parse_args()

    study = read_summary(args.summary)
    prefix = pc.safe_stem(args.prefix or study["name"])
    plt = pc.pyplot()
    pc.make_out_dir(args.out)
    written = []
    pc.save(figure_pareto(plt, study), args.out, f"{prefix}_pareto", args.format, written)
    combos = combos_of(study["cells"])
    for combo in combos:
        suffix = ("" if len(combos) == 1 else
                  pc.safe_stem(f"_w{combo[0]:g}_c1-{combo[1]:g}_c2-{combo[2]:g}"))
        pc.save(figure_heatmaps(plt, study, combo, len(combos) > 1), args.out,
                f"{prefix}_heatmaps{suffix}", args.format, written)
    pc.print_written(written)


if __name__ == "__main__":
    pc.run_main(main)

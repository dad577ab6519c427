#!/usr/bin/python3
"""The robustness study's table and figures, from a suite cells file (`etdmpc suite` on
data/studies/robustness.json: each example under an imperfect network, wind, sensor noise and
faults; docs/suite-format.md).

A cell's *ratios* are its steady centroid and pairwise maxima over the judging thresholds (the
cells' thresholds_m, from the scenario's metrics): 1 on a threshold. A cell *holds* when both
ratios are at most 2 (within twice both thresholds); a cell without a steady window (a null
max_steady) counts as failed. Its *error* is max(centroid ratio, pairwise ratio). A
configuration's *group* is its "configuration_group" (the label of a configuration with "vary")
or, without one, its label; the loss-0 point of the groups "loss", "delay" and "wind" (and the
messages baseline) is the "ideal network" configuration under the same controller.

Writes, in OUT:
  PREFIX_table.md      one row per family x controller x configuration: cells, median and worst
                       centroid and pairwise ratios, the cells that hold, the least zone
                       clearance and the cells that entered a zone, median solves, messages sent,
                       delivered share and kB sent, failed solves; above it, per family, the
                       smallest loss at which a cell fails (every group that varies the
                       loss, per controller; a group "P, loss" starts from "P, ideal network")
  PREFIX_loss.FMT      per family (a column): worst and median error against network.loss, one
                       line per loss group x controller; the least zone clearance below
  PREFIX_delay.FMT     the same against network.delay_periods (groups "delay", "delay with
                       jitter" and "delay, no compensation")
  PREFIX_messages.FMT  per family: median messages and kB sent, "ideal network" against
                       "on-change" at loss 0 (event controller), the median error above the bars
  PREFIX_wind.FMT      the same as loss against wind.speed_mps (group "wind")
  PREFIX_faults.md     one row per family x controller x configuration with a fault or failure
                       detection: cells, the cells within 2x, the cells whose remaining
                       formation is back within 2x within 30 s of the first declaration of a
                       faulty UAV (reformed_after_s), the median and worst time from the fault
                       to that declaration, the least distance to a silent UAV, the false
                       declarations, the cells that entered a zone
A figure whose configurations are not in the input (e.g. a study still being flown) is written
all the same, with a note in its panels.

Usage: plot_robustness.py CELLS.jsonl --out DIR [--prefix robustness] [--format png|pdf|svg]
Prints the paths written. Exit code 2 with a one-line error on bad input; nothing is written then.
"""
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

IDEAL = "ideal network"   # the configuration that is each sweep's zero point
HOLD_RATIO = 2.0          # a cell holds within twice both thresholds
FAILED = math.inf         # the ratio of a cell without a steady window

# The sweeps drawn: figure name -> (groups, varied path suffix, axis label, groups whose zero
# point is IDEAL under the same controller).
# The loss figure draws every group that varies the loss (loss_groups), found in the input.
SWEEPS = {
    "loss": ([], "loss", "message loss probability (network.loss)", {"loss"}),
    "delay": (["delay", "delay with jitter", "delay, no compensation"], "delay_periods",
              "delay (periods, network.delay_periods)", {"delay"}),
    "wind": (["wind"], "speed_mps", "wind speed (m/s, wind.speed_mps)", {"wind"}),
}
CONTROLLER_MARKERS = {"event": "o", "distributed": "s"}


# --- reading --------------------------------------------------------------------------------------

def read_cells(path):
    """The cells of `path`, checked; BadInput on anything that is not a complete suite line, or
    on a cell flown twice."""
    cells = pc.suite_cells(path, lambda line, where: (where, read_cell(line, where)))
    seen = set()
    for where, cell in cells:
        key = (cell["scenario"], cell["configuration"], cell["controller"], cell["seed"])
        if key in seen:
            raise pc.BadInput(f"{where}: cell flown twice ({', '.join(map(str, key))}); "
                              "two studies in one file?")
        seen.add(key)
    return [cell for _, cell in cells]


def read_cell(line, where):
    """One cells line's readings, each checked (pc.field / pc.number name the field)."""
    r = pc.field(line, "result", where, dict)
    w = where + ".result"
    thresholds = pc.field(r, "thresholds_m", w, dict)
    centroid = pc.field(r, "centroid_error_m", w, dict)
    pairwise = pc.field(r, "pairwise_error_m", w, dict)
    network = pc.field(r, "network", w, dict)
    varied = line.get("varied", {})
    if not isinstance(varied, dict):
        raise pc.BadInput(f"{where}.varied: expected an object")
    group = line.get("configuration_group")
    if group is not None and not isinstance(group, str):
        raise pc.BadInput(f"{where}.configuration_group: expected a string")
    configuration = pc.field(line, "configuration", where, str)
    judge = {k: pc.number(thresholds, k, w + ".thresholds_m") for k in ("centroid", "pairwise")}
    for k, v in judge.items():
        if v <= 0:
            raise pc.BadInput(f"{w}.thresholds_m.{k}: expected a threshold > 0 m")
    faults = pc.field(r, "faults", w, list)
    detection = r.get("fault_detection")
    if detection is not None:
        detection = read_detection(detection, w + ".fault_detection", faults)
    return {
        "faults": len(faults),
        "detection": detection,
        "family": pc.field(line, "family", where, str),
        "scenario": pc.field(line, "scenario", where, str),
        "configuration": configuration,
        "group": group or configuration,
        "varied": varied,
        "controller": pc.field(line, "controller", where, str),
        "seed": pc.field(line, "seed", where, (int, str)),
        "centroid": ratio(pc.number(centroid, "max_steady", w + ".centroid_error_m",
                                    allow_null=True), judge["centroid"]),
        "pairwise": ratio(pc.number(pairwise, "max_steady", w + ".pairwise_error_m",
                                    allow_null=True), judge["pairwise"]),
        "clearance": pc.number(r, "least_zone_clearance_m", w, allow_null=True),
        "solves": pc.number(r, "solves", w),
        "sent": pc.number(network, "sent", w + ".network"),
        "delivered": pc.number(network, "delivered", w + ".network"),
        "bytes": pc.number(network, "bytes", w + ".network"),
        "failed_solves": pc.number(r, "failed_solves", w),
    }


def read_detection(d, where, faults):
    """A cell's failure-detection readings: the first declaration of each faulty UAV after its
    fault (None: never declared), the re-forming time, the least distance to a silent UAV and the
    false declarations."""
    declared = {}
    for k, e in enumerate(pc.field(d, "declared", where, list)):
        w = f"{where}.declared[{k}]"
        declared[pc.field(e, "agent", w, int)] = pc.number(e, "first_s", w, allow_null=True)
    delays = []
    for k, f in enumerate(faults):
        w = f"{where[: -len('.fault_detection')]}.faults[{k}]"
        agent = pc.field(f, "agent", w, int)
        first = declared.get(agent)
        delays.append(None if first is None else first - pc.number(f, "from_s", w))
    return {
        "delays": delays,
        "reformed": pc.number(d, "reformed_after_s", where, allow_null=True),
        "to_silent": pc.number(d, "least_separation_to_silent_m", where, allow_null=True),
        "false": pc.number(d, "false_declarations", where),
    }


def ratio(value, threshold):
    """A steady maximum over its threshold; FAILED when there is no steady maximum."""
    return FAILED if value is None else value / threshold


def varied_value(varied, suffix):
    """The number varied along the path ending in `suffix` (e.g. "loss"), or None."""
    for key, value in varied.items():
        if key.split(".")[-1] == suffix and isinstance(value, (int, float)) \
                and not isinstance(value, bool):
            return float(value)
    return None


# --- rows: one per family x controller x configuration --------------------------------------------

def rows_of(cells):
    """One row per family x controller x configuration, with its statistics over the cells.

    Order: families, then groups, in order of first appearance; a group's configurations by the
    values they vary; controllers in order of first appearance. (Cells finish in any order on
    several threads, so plain first appearance would scatter a sweep's points.)"""
    order = {}
    for kind in ("family", "group", "controller"):
        order[kind] = {}
        for c in cells:
            order[kind].setdefault(c[kind], len(order[kind]))
    grouped = {}
    for c in cells:
        grouped.setdefault((c["family"], c["controller"], c["configuration"]), []).append(c)

    def sort_key(key):
        first = grouped[key][0]
        values = [v for _, v in sorted(first["varied"].items())
                  if isinstance(v, (int, float)) and not isinstance(v, bool)]
        return (order["family"][key[0]], order["group"][first["group"]], values,
                order["controller"][key[1]])
    return [row_of(key, grouped[key]) for key in sorted(grouped, key=sort_key)]


def row_of(key, cells):
    """The statistics of one family x controller x configuration over its cells."""
    family, controller, configuration = key
    clearances = [c["clearance"] for c in cells if c["clearance"] is not None]
    errors = [max(c["centroid"], c["pairwise"]) for c in cells]
    shares = [c["delivered"] / c["sent"] for c in cells if c["sent"] > 0]
    return {
        "family": family,
        "controller": controller,
        "configuration": configuration,
        "group": cells[0]["group"],
        "varied": cells[0]["varied"],
        "cells": len(cells),
        "centroid_median": statistics.median(c["centroid"] for c in cells),
        "centroid_worst": max(c["centroid"] for c in cells),
        "pairwise_median": statistics.median(c["pairwise"] for c in cells),
        "pairwise_worst": max(c["pairwise"] for c in cells),
        "error_median": statistics.median(errors),
        "error_worst": max(errors),
        "hold": sum(1 for c in cells if holds(c)),
        "clearance": min(clearances) if clearances else None,
        "entered": sum(1 for x in clearances if x < 0) if clearances else None,
        "solves": statistics.median(c["solves"] for c in cells),
        "sent": statistics.median(c["sent"] for c in cells),
        "delivered_share": statistics.median(shares) if shares else None,
        "kb": statistics.median(c["bytes"] / 1000.0 for c in cells),
        "failed_solves": sum(c["failed_solves"] for c in cells),
    }


def holds(cell):
    """Within twice both thresholds (FAILED, a missing steady window, never is)."""
    return cell["centroid"] <= HOLD_RATIO and cell["pairwise"] <= HOLD_RATIO


def fails(row):
    """Some cell does not hold, or some cell entered a zone."""
    return row["hold"] < row["cells"] or bool(row["entered"])


def find_row(rows, family, controller, configuration):
    for row in rows:
        if (row["family"], row["controller"], row["configuration"]) == (family, controller,
                                                                       configuration):
            return row
    return None


def zero_configuration(group, zero_groups):
    """The configuration that is the x = 0 point of `group`: IDEAL for the plain sweeps in
    `zero_groups`; "<prefix>, ideal network" for a group "<prefix>, loss" (a loss sweep under
    other settings, e.g. another trigger); None otherwise."""
    if group in zero_groups:
        return IDEAL
    if group.endswith(", loss"):
        return group[: -len("loss")] + IDEAL
    return None


def sweep(rows, family, group, controller, suffix, zero=None):
    """[(x, row)] of one group under one controller in one family, by the value varied along
    `suffix`; with configuration `zero` (if given and flown) at x = 0."""
    points = [(varied_value(r["varied"], suffix), r) for r in rows
              if (r["family"], r["group"], r["controller"]) == (family, group, controller)]
    points = [(x, r) for x, r in points if x is not None]
    if points and zero is not None and all(x != 0 for x, _ in points):
        baseline = find_row(rows, family, controller, zero)
        if baseline is not None:
            points.append((0.0, baseline))
    return sorted(points, key=lambda p: p[0])


def loss_groups(rows):
    """Every group that varies the loss, in order of first appearance (e.g. "loss", "loss,
    1-period delay", "ahead, 2/instant, loss")."""
    return ordered(r["group"] for r in rows if varied_value(r["varied"], "loss") is not None
                   and r["group"] != "on-change" and "on-change" not in r["group"])


def ordered(values):
    """`values` without repeats, in order of first appearance."""
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


# --- the table ------------------------------------------------------------------------------------

def fmt_ratio(value):
    return "-" if value == FAILED else f"{value:.2f}"


def fmt_number(value, digits=0):
    return "-" if value is None else f"{value:.{digits}f}"


def fmt_count(value):
    """A median count: whole, or with its .5 when the median falls between two counts."""
    return fmt_number(value, 1 if value % 1 else 0)


def family_sentence(rows, family):
    """One sentence: per loss group and controller, the smallest loss at which a cell fails."""
    parts = []
    for group in loss_groups(rows):
        controllers = ordered(r["controller"] for r in rows
                              if (r["family"], r["group"]) == (family, group))
        verdicts = []
        for controller in controllers:
            points = sweep(rows, family, group, controller, "loss",
                           zero_configuration(group, {"loss"}))
            if not points:
                continue
            failing = [x for x, r in points if fails(r)]
            verdicts.append(f"{controller} first fails at loss {failing[0]:g}" if failing
                            else f"{controller} holds up to {points[-1][0]:g}")
        if verdicts:
            parts.append(f"{group}: " + ", ".join(verdicts))
    if not parts:
        return f"**{family}**: no loss sweep in the input."
    return f"**{family}** — " + "; ".join(parts) + "."


def table(rows):
    """The Markdown text: the legend, a sentence per family, and the table."""
    families = ordered(r["family"] for r in rows)
    lines = ["Ratios: the steady maximum over its judging threshold (median and worst over the "
             "cells; \"-\": no steady window, counted as failed). A cell holds within twice both "
             "thresholds; a sweep fails at the first point where a cell does not hold or enters "
             "a zone (loss 0 of \"loss\": the ideal network).", ""]
    lines += [family_sentence(rows, f) + "  " for f in families]
    lines += ["",
              "| family | controller | configuration | cells | centroid ratio median | "
              "centroid ratio worst | pairwise ratio median | pairwise ratio worst | "
              "within 2x | least zone clearance m | entered | median solves | "
              "median messages sent | median delivered share | median kB sent | failed solves |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['family']} | {r['controller']} | {r['configuration']} | {r['cells']} | "
            f"{fmt_ratio(r['centroid_median'])} | {fmt_ratio(r['centroid_worst'])} | "
            f"{fmt_ratio(r['pairwise_median'])} | {fmt_ratio(r['pairwise_worst'])} | "
            f"{r['hold']}/{r['cells']} | {fmt_number(r['clearance'], 1)} | "
            f"{fmt_number(r['entered'])} | {fmt_count(r['solves'])} | {fmt_count(r['sent'])} | "
            f"{fmt_number(r['delivered_share'], 3)} | {fmt_number(r['kb'], 1)} | "
            f"{fmt_number(r['failed_solves'])} |")
    return "\n".join(lines) + "\n"


REFORM_WITHIN_S = 30.0  # the remaining formation is back within 2x this soon after a declaration


def faults_table(cells):
    """The Markdown text of the faults table (module docstring), or a note without such cells."""
    grouped = {}
    for c in cells:
        if c["faults"] or c["detection"] is not None:
            grouped.setdefault((c["family"], c["controller"], c["configuration"]), []).append(c)
    if not grouped:
        return "No cell in the input has a fault or failure detection.\n"
    lines = ["Within 2x: both steady maxima (over the UAVs that remain, with detection on) within "
             "twice their thresholds. Reformed: back within 2x, to the end, within "
             f"{REFORM_WITHIN_S:g} s of the first declaration of a faulty UAV. Declared after: "
             "from the fault to its first declaration (median, worst; \"never\" counts as worst). "
             "\"-\": detection off, or nothing to report.", "",
             "| family | controller | configuration | cells | within 2x | reformed within 30 s | "
             "declared after s median | declared after s worst | least distance to silent m | "
             "false declarations | entered a zone |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (family, controller, configuration), group in grouped.items():
        detected = [c["detection"] for c in group if c["detection"] is not None]
        reformed = "-"
        delays_median = delays_worst = to_silent = false = "-"
        if detected:
            ok = sum(1 for d in detected if d["reformed"] is not None
                     and d["reformed"] <= REFORM_WITHIN_S)
            reformed = f"{ok}/{len(detected)}" if any(c["faults"] for c in group) else "-"
            delays = [x for d in detected for x in d["delays"]]
            if delays:
                known = [x for x in delays if x is not None]
                never = len(known) < len(delays)
                delays_median = fmt_number(statistics.median(known), 1) if known else "never"
                delays_worst = "never" if never else fmt_number(max(known), 1)
            distances = [d["to_silent"] for d in detected if d["to_silent"] is not None]
            to_silent = fmt_number(min(distances), 1) if distances else "-"
            false = fmt_number(sum(d["false"] for d in detected))
        entered = sum(1 for c in group if c["clearance"] is not None and c["clearance"] < 0)
        lines.append(f"| {family} | {controller} | {configuration} | {len(group)} | "
                     f"{sum(1 for c in group if holds(c))}/{len(group)} | {reformed} | "
                     f"{delays_median} | {delays_worst} | {to_silent} | {false} | {entered} |")
    return "\n".join(lines) + "\n"


# --- the figures ----------------------------------------------------------------------------------

def finite(value):
    """A value to plot: FAILED (no steady window) is left out as NaN."""
    return math.nan if value == FAILED else value


def note(ax, text):
    """A panel that has nothing to draw says why."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9,
            color="0.35", wrap=True)
    ax.set_xticks([])
    ax.set_yticks([])


def sweep_figure(plt, rows, families, name, title):
    """Per family a column: worst and median error (top) and least zone clearance (bottom)
    against the varied value of the sweep `name` (SWEEPS)."""
    groups, suffix, xlabel, zero_groups = SWEEPS[name]
    if name == "loss":
        groups = loss_groups(rows)
    combos = [(g, c) for g in groups
              for c in ordered(r["controller"] for r in rows if r["group"] == g)]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colour = {combo: colours[k % len(colours)] for k, combo in enumerate(combos)}
    has_zones = {f: any(r["clearance"] is not None for r in rows if r["family"] == f)
                 for f in families}
    fig, axes = plt.subplots(2, len(families), figsize=(4.4 * len(families) + 0.6, 7.0),
                             squeeze=False, gridspec_kw={"height_ratios": [3, 2]})
    drawn = []
    for j, family in enumerate(families):
        top, bottom = axes[0][j], axes[1][j]
        series = [(combo, sweep(rows, family, combo[0], combo[1], suffix,
                                zero_configuration(combo[0], zero_groups))) for combo in combos]
        series = [(combo, points) for combo, points in series if points]
        top.set_title(family)
        if not series:
            absent = "\n".join(f'"{g}"' for g in groups)
            note(top, f"none of the configurations\n{absent}\nfor this family in the input")
            note(bottom, "no sweep in the input" if has_zones[family] else "no zones")
            continue
        draw_errors(top, series, colour)
        if has_zones[family]:
            draw_clearance(bottom, series, colour)
        else:
            note(bottom, "no zones")
        xs = sorted({x for _, points in series for x, _ in points})
        margin = 0.05 * (xs[-1] - xs[0]) or 0.5
        for ax in (top, bottom):
            if has_zones[family] or ax is top:
                ax.set_xlim(xs[0] - margin, xs[-1] + margin)
                ax.set_xticks(xs)
                ax.set_xticklabels([f"{x:g}" for x in xs], fontsize=8)
                ax.set_xlabel(xlabel, fontsize=9)
        drawn += [combo for combo, _ in series if combo not in drawn]
        if j == 0:
            top.set_ylabel("steady error / threshold\n(max of centroid, pairwise)")
            bottom.set_ylabel("least zone clearance (m)")
    fig.suptitle(title)
    legend(plt, fig, [c for c in combos if c in drawn], colour)
    fig.tight_layout(rect=(0, 0.06 if drawn else 0, 1, 1))
    return fig


def draw_errors(ax, series, colour):
    """Worst (solid) and median (dotted, hollow markers) error per series; lines at 2 and 1."""
    for combo, points in series:
        xs = [x for x, _ in points]
        marker = CONTROLLER_MARKERS.get(combo[1], "D")
        ax.plot(xs, [finite(r["error_worst"]) for _, r in points], marker=marker, ms=4,
                color=colour[combo], lw=1.3)
        ax.plot(xs, [finite(r["error_median"]) for _, r in points], marker=marker, ms=4,
                color=colour[combo], lw=1.0, ls=":", mfc="none")
    ax.axhline(HOLD_RATIO, color="#d62728", lw=0.9, ls="--")
    ax.axhline(1.0, color="0.4", lw=0.9, ls="--")
    values = [finite(r[k]) for _, points in series for _, r in points
              for k in ("error_worst", "error_median")]
    positive = [v for v in values if v > 0] + [1.0, HOLD_RATIO]
    if len(positive) > 2:
        log_axis(ax, min(positive), max(positive))
    missing = [r["error_worst"] == FAILED for _, points in series for _, r in points]
    if all(missing):
        ax.text(0.5, 0.5, "no cell has a steady window\n(flights shorter than the metrics' "
                "steady_after_s?)", transform=ax.transAxes, ha="center", va="center",
                fontsize=9, color="0.35")
    elif any(missing):
        ax.text(0.02, 0.02, "missing points: a cell without a steady window", fontsize=7,
                transform=ax.transAxes, color="0.35")


def log_axis(ax, low, high):
    """A log y axis labelled in plain numbers (0.1, 2, 5); the minor ticks labelled too when the
    range spans less than a decade (otherwise they would crowd)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter
    ax.set_yscale("log")
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    ax.yaxis.set_major_formatter(plain)
    ax.yaxis.set_minor_formatter(plain if high / low < 10 else NullFormatter())


def draw_clearance(ax, series, colour):
    """Least zone clearance over the cells per series, with a line at 0 (the zone's edge)."""
    for combo, points in series:
        pts = [(x, r["clearance"]) for x, r in points if r["clearance"] is not None]
        ax.plot([x for x, _ in pts], [y for _, y in pts], color=colour[combo], lw=1.3,
                marker=CONTROLLER_MARKERS.get(combo[1], "D"), ms=4)
    ax.axhline(0.0, color="#d62728", lw=0.9, ls="--")


def legend(plt, fig, combos, colour):
    """One legend below the panels: the series' colours, then what the line styles mean."""
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=colour[c], marker=CONTROLLER_MARKERS.get(c[1], "D"), ms=4,
                      label=f"{c[0]} / {c[1]}") for c in combos]
    if not handles:
        return
    handles += [Line2D([], [], color="k", lw=1.3, label="worst over cells"),
                Line2D([], [], color="k", lw=1.0, ls=":", label="median over cells"),
                Line2D([], [], color="#d62728", lw=0.9, ls="--", label="2 x threshold / zone edge"),
                Line2D([], [], color="0.4", lw=0.9, ls="--", label="threshold")]
    fig.legend(handles=handles, loc="lower center", ncol=min(4, len(handles)), fontsize=8,
               frameon=False)


def messages_figure(plt, rows, families):
    """Per family: median messages (left axis) and kB sent (right axis) on the ideal network
    and under on-change transmission at loss 0, event controller; the median error above."""
    fig, axes = plt.subplots(1, len(families), figsize=(4.4 * len(families) + 0.6, 4.4),
                             squeeze=False)
    for ax, family in zip(axes[0], families):
        ax.set_title(family)
        ideal = find_row(rows, family, "event", IDEAL)
        change = [r for r in rows if (r["family"], r["group"], r["controller"]) ==
                  (family, "on-change", "event") and varied_value(r["varied"], "loss") in (None, 0)]
        bars = [(IDEAL, ideal), ("on-change, loss 0", change[0] if change else None)]
        if all(r is None for _, r in bars):
            note(ax, f'no "{IDEAL}" or "on-change" (loss 0)\nevent cells in the input')
            continue
        draw_message_bars(ax, bars)
    fig.suptitle("Traffic: every-instant against on-change\ntransmission (event controller)")
    fig.tight_layout()
    return fig


def draw_message_bars(ax, bars):
    """Messages (left axis) and kB (right axis) bars per configuration (label, row or None:
    not in the input, said in its slot), the median error above each pair."""
    right = ax.twinx()
    right.grid(False)
    width = 0.36
    xs = range(len(bars))
    present = [(x, r) for x, (_, r) in zip(xs, bars) if r is not None]
    top_sent = max(r["sent"] for _, r in present) or 1.0
    top_kb = max(r["kb"] for _, r in present) or 1.0
    ax.bar([x - width / 2 for x, _ in present], [r["sent"] for _, r in present], width,
           color="#1f77b4", label="messages sent")
    right.bar([x + width / 2 for x, _ in present], [r["kb"] for _, r in present], width,
              color="#ff7f0e", label="kB sent")
    ax.set_ylim(0, top_sent * 1.3)
    right.set_ylim(0, top_kb * 1.3)
    for x, (_, r) in zip(xs, bars):
        if r is None:
            ax.text(x, 0.5, "not in the input", ha="center", va="center", fontsize=8,
                    color="0.35", transform=ax.get_xaxis_transform())
            continue
        # Above the taller of the pair, in axes fractions (the two axes differ in scale).
        height = max(r["sent"] / (top_sent * 1.3), r["kb"] / (top_kb * 1.3))
        ax.text(x, height + 0.02, f"median error {fmt_ratio(r['error_median'])}", ha="center",
                va="bottom", fontsize=8, transform=ax.get_xaxis_transform())
    ax.set_xticks(list(xs))
    ax.set_xticklabels([label for label, _ in bars], fontsize=8)
    ax.set_xlim(-0.6, len(bars) - 0.4)
    ax.set_ylabel("median messages sent", color="#1f77b4")
    right.set_ylabel("median kB sent", color="#ff7f0e")
    handles = ax.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper right", fontsize=7)


# --- main -----------------------------------------------------------------------------------------

def write_text(out_dir, name, text, written):
    """out_dir/name, through a temporary name so that no half-written file is left."""
    path = os.path.join(out_dir, name)
    temporary = os.path.join(out_dir, f".{name}.tmp")
    with open(temporary, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(temporary, path)
    written.append(path)


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("cells", help="the suite's cells file (.jsonl), complete or still growing")
    parser.add_argument("--out", required=True, help="folder for the table and figures")
    parser.add_argument("--prefix", default="robustness", help="file name prefix (default: "
                        "robustness)")
    parser.add_argument("--format", default="png", choices=["png", "pdf", "svg"],
                        help="figure format (default: png)")
    args = parser.parse_args()
    # Everything is read and checked before the output folder is made.
    cells = read_cells(args.cells)
    rows = rows_of(cells)
    families = ordered(r["family"] for r in rows)
    text = table(rows)
    faults_text = faults_table(cells)
    plt = pc.pyplot()
    pc.make_out_dir(args.out)
    written = []
    write_text(args.out, f"{args.prefix}_table.md", text, written)
    write_text(args.out, f"{args.prefix}_faults.md", faults_text, written)
    titles = {"loss": "Message loss", "delay": "Message delay", "wind": "Wind"}
    for name in ("loss", "delay"):
        pc.save(sweep_figure(plt, rows, families, name, titles[name]), args.out,
                f"{args.prefix}_{name}", args.format, written)
    pc.save(messages_figure(plt, rows, families), args.out, f"{args.prefix}_messages",
            args.format, written)
    pc.save(sweep_figure(plt, rows, families, "wind", titles["wind"]), args.out,
            f"{args.prefix}_wind", args.format, written)
    pc.print_written(written)


if __name__ == "__main__":
    pc.run_main(main)

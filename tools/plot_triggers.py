#!/usr/bin/python3
"""The trigger study's curves, table and figures, from a suite cells file (`etdmpc suite` on a
spec whose configurations vary the trigger thresholds, e.g. data/studies/trigger-study.json;
docs/triggers.md, "The trigger study").

A *policy* is a configuration group (a configuration with "vary": one point per threshold) or a
single configuration (time-triggered, centralized, round robin). For each point it reads, over the
run seeds: the solve fraction (solves / (N x instants)), the steady centroid and pairwise maxima,
and the runs *within* the judging thresholds (the cells' thresholds_m, from the scenario's
metrics). A run's error is max(centroid / judge, pairwise / judge), 1 on a threshold; a point's
worst error is the largest over its runs, its median error their median. The curve and the Pareto
front use the worst (--statistic worst, for seeds of one scenario: every seed must hold) or the
median (--statistic median, for a family of scenarios: the typical one).

Writes, in OUT/PREFIX_KIND:
  curves.json  etdmpc.trigger-curves/1: every point, and the Pareto front over all of them
               (median solve fraction against the chosen error, both smaller is better)
  table.md     the points as a markdown table
  curve        the chosen error against median solve fraction, one line per policy through its
               thresholds; the Pareto front dashed
  calibration  the asked threshold against the achieved steady maximum (median over seeds, bars
               to the worst), centre and pairwise
  ecdf         the empirical distribution of the periods between an agent's solves, per policy
               at the threshold point --at (default: the varied value nearest the judge's)
  conditions   solves per deciding condition, per policy at that point

Usage: plot_triggers.py CELLS.jsonl --out DIR [--family NAME] [--prefix NAME]
       [--format png|pdf|svg] [--statistic worst|median] [--at EPS_O]
By default every cell counts towards its configuration's point, whatever its scenario (a generated
family is meant to be pooled); --family draws one family (the suite's "family" of a scenario
entry, e.g. "Example 3") alone.
Prints the paths written. Exit code 2 with a one-line error on bad input; nothing is written then.
"""
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

CURVES_SCHEMA = "etdmpc.trigger-curves/1"


def read_lines(path):
    return pc.suite_cells(path, read_line)


def read_line(line, where):
    r = pc.field(line, "result", where, dict)
    w = where + ".result"
    thresholds = pc.field(r, "thresholds_m", w, dict)
    centroid = pc.field(r, "centroid_error_m", w, dict)
    pairwise = pc.field(r, "pairwise_error_m", w, dict)
    varied = line.get("varied", {})
    if not isinstance(varied, dict):
        raise pc.BadInput(f"{where}.varied: expected an object")
    intervals = pc.field(r, "inter_solve_periods", w, list)
    if not all(isinstance(k, int) and k >= 0 for k in intervals):
        raise pc.BadInput(f"{w}.inter_solve_periods: expected counts >= 0")
    by_condition = pc.field(r, "solves_by_condition", w, dict)
    for name in by_condition:
        pc.number(by_condition, name, f"{w}.solves_by_condition")
    clearance = r.get("least_zone_clearance_m")
    if clearance is not None:
        clearance = pc.number(r, "least_zone_clearance_m", w)
    return {
        "family": pc.field(line, "family", where, str),
        "clearance": clearance,
        "configuration": pc.field(line, "configuration", where, str),
        "group": line.get("configuration_group") or pc.field(line, "configuration", where, str),
        "controller": pc.field(line, "controller", where, str),
        "varied": varied,
        "judge_centroid": pc.number(thresholds, "centroid", w + ".thresholds_m"),
        "judge_pairwise": pc.number(thresholds, "pairwise", w + ".thresholds_m"),
        "centroid": pc.number(centroid, "max_steady", w + ".centroid_error_m", allow_null=True),
        "pairwise": pc.number(pairwise, "max_steady", w + ".pairwise_error_m", allow_null=True),
        "fraction": pc.number(r, "solve_fraction", w),
        "messages": pc.number(r, "messages", w),
        "intervals": intervals,
        "by_condition": by_condition,
    }


def asked(varied, suffix):
    """The varied value of the path ending in `suffix` (e.g. "eps_o"), or None."""
    for key, value in varied.items():
        if key.split(".")[-1] == suffix and isinstance(value, (int, float)):
            return float(value)
    return None


def points_of(lines):
    """One point per configuration x controller."""
    order, cells = [], {}
    for line in lines:
        key = (line["configuration"], line["controller"])
        if key not in cells:
            order.append(key)
            cells[key] = []
        cells[key].append(line)
    points = []
    for key in order:
        runs = cells[key]
        first = runs[0]
        if any(r["centroid"] is None or r["pairwise"] is None for r in runs):
            raise pc.BadInput(f"{key[0]} / {key[1]}: a run has no steady window (flight shorter "
                              "than metrics.steady_after_s?)")
        worst = [max(r["centroid"] / r["judge_centroid"], r["pairwise"] / r["judge_pairwise"])
                 for r in runs]
        intervals = []
        for r in runs:
            for k, count in enumerate(r["intervals"]):
                intervals += [k] * count
        conditions = {}
        for r in runs:
            for name, n in r["by_condition"].items():
                conditions[name] = conditions.get(name, 0) + n
        group = first["group"]
        points.append({
            "policy": group,
            "configuration": key[0],
            "controller": key[1],
            "varied": first["varied"],
            "eps_o": asked(first["varied"], "eps_o"),
            "eps_p": asked(first["varied"], "eps_p"),
            "runs": len(runs),
            "within": sum(1 for r in runs if r["centroid"] <= r["judge_centroid"]
                          and r["pairwise"] <= r["judge_pairwise"]),
            "judge_m": {"centroid": first["judge_centroid"], "pairwise": first["judge_pairwise"]},
            "median_solve_fraction": statistics.median(r["fraction"] for r in runs),
            "max_solve_fraction": max(r["fraction"] for r in runs),
            "median_messages": statistics.median(r["messages"] for r in runs),
            "least_zone_clearance_m": min((r["clearance"] for r in runs
                                           if r["clearance"] is not None), default=None),
            "centroid_max_steady_m": {"median": statistics.median(r["centroid"] for r in runs),
                                      "max": max(r["centroid"] for r in runs)},
            "pairwise_max_steady_m": {"median": statistics.median(r["pairwise"] for r in runs),
                                      "max": max(r["pairwise"] for r in runs)},
            "worst_error": max(worst),
            "median_error": statistics.median(worst),
            "inter_solve_periods": {
                "median": statistics.median(intervals) if intervals else None,
                "count": len(intervals)},
            "solves_by_condition": conditions,
            "_intervals": intervals,
        })
    # Cells finish in any order on several threads: policies in order of first appearance, each
    # one's points by the values it varies (e.g. eps_o, then eps_p).
    first = {}
    for p in points:
        first.setdefault(p["policy"], len(first))
    points.sort(key=lambda p: (first[p["policy"]],
                               [v for _, v in sorted(p["varied"].items())
                                if isinstance(v, (int, float))]))
    return points


def pareto(points, key):
    """Indices of the points no other beats in both median solve fraction and error `key`."""
    front = []
    for i, p in enumerate(points):
        a = (p["median_solve_fraction"], p[key])
        dominated = any(
            (q["median_solve_fraction"], q[key]) != a
            and q["median_solve_fraction"] <= a[0] and q[key] <= a[1]
            for q in points)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: points[i]["median_solve_fraction"])


def table(points, front):
    rows = ["| policy | asked | runs within | median (max) solve fraction | "
            "centre max steady m, median (worst) | pairwise max steady m, median (worst) | "
            "least zone clearance m | Pareto |",
            "|---|---|---|---|---|---|---|---|"]
    for i, p in enumerate(points):
        clearance = ("—" if p["least_zone_clearance_m"] is None
                     else f"{p['least_zone_clearance_m']:.0f}")
        asked_values = ", ".join(f"{k.split('.')[-1]}={v:g}" if isinstance(v, (int, float))
                                 else f"{k.split('.')[-1]}={json.dumps(v)}"
                                 for k, v in p["varied"].items()) or "—"
        rows.append(
            f"| {p['policy']} | {asked_values} | {p['within']}/{p['runs']} | "
            f"{p['median_solve_fraction']:.3f} ({p['max_solve_fraction']:.3f}) | "
            f"{p['centroid_max_steady_m']['median']:.1f} ({p['centroid_max_steady_m']['max']:.1f}) | "
            f"{p['pairwise_max_steady_m']['median']:.1f} ({p['pairwise_max_steady_m']['max']:.1f}) | "
            f"{clearance} | {'yes' if i in front else ''} |")
    return "\n".join(rows)


def policies(points):
    out = []
    for p in points:
        if p["policy"] not in out:
            out.append(p["policy"])
    return out


def draw(points, front, key, out_dir, prefix, fmt, at, written):
    plt = pc.pyplot()
    names = policies(points)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colour = {name: colours[k % len(colours)] for k, name in enumerate(names)}
    markers = "osD^v<>pXh*"
    marker = {name: markers[k % len(markers)] for k, name in enumerate(names)}

    fig, ax = plt.subplots(figsize=(8.0, 5.2))
    for name in names:
        pts = sorted((p for p in points if p["policy"] == name),
                     key=lambda p: p["median_solve_fraction"])
        ax.plot([p["median_solve_fraction"] for p in pts], [p[key] for p in pts],
                marker=marker[name], color=colour[name], label=name, lw=1.2)
    ax.plot([points[i]["median_solve_fraction"] for i in front],
            [points[i][key] for i in front], "k--", lw=0.8, label="Pareto front")
    ax.axhline(1.0, color="grey", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xlabel("median solve fraction (solves / time-triggered solves)")
    ax.set_ylabel("steady error / judging threshold, " +
                  ("worst run" if key == "worst_error" else "median run"))
    ax.set_title("Solves against the error they hold (1 = on the threshold)")
    ax.legend(loc="best", fontsize=7)
    pc.save(fig, out_dir, f"{prefix}_curve", fmt, written)

    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.2))
    for ax, key, reading, label in ((axes[0], "eps_o", "centroid_max_steady_m", "centre"),
                                    (axes[1], "eps_p", "pairwise_max_steady_m", "pairwise")):
        low, top = float("inf"), 0.0
        for name in names:
            pts = sorted((p for p in points if p["policy"] == name and p[key] is not None),
                         key=lambda p: p[key])
            if not pts:
                continue
            x = [p[key] for p in pts]
            median = [p[reading]["median"] for p in pts]
            worst = [p[reading]["max"] for p in pts]
            ax.errorbar(x, median, yerr=[[0] * len(x), [w - m for w, m in zip(worst, median)]],
                        marker=marker[name], color=colour[name], label=name, capsize=2, lw=1.0)
            low, top = min(low, min(x)), max(top, max(x))
        if top > 0:
            ax.plot([low, top], [low, top], color="grey", lw=1.0, ls="--", label="achieved = asked")
        ax.set_xlabel(f"asked {key} (m)")
        ax.set_ylabel(f"achieved steady {label} maximum (m)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"Calibration: {label}")
    axes[1].legend(loc="best", fontsize=6)
    pc.save(fig, out_dir, f"{prefix}_calibration", fmt, written)

    chosen = at_point(points, at)
    fig, ax = plt.subplots(figsize=(7.0, 4.4))
    for p in chosen:
        values = sorted(p["_intervals"])
        if not values:
            continue
        n = len(values)
        ax.step(values, [(k + 1) / n for k in range(n)], where="post", color=colour[p["policy"]],
                label=p["policy"])
    ax.set_xlabel("periods between an agent's solves")
    ax.set_ylabel("share of inter-solve intervals ≤ x")
    ax.set_title("Inter-event times" + (f" at eps_o = {at:g} m" if at is not None else ""))
    ax.legend(loc="lower right", fontsize=7)
    pc.save(fig, out_dir, f"{prefix}_ecdf", fmt, written)

    fig, ax = plt.subplots(figsize=(8.0, 4.4))
    conditions = []
    for p in chosen:
        for name in p["solves_by_condition"]:
            if name not in conditions:
                conditions.append(name)
    bottom = [0.0] * len(chosen)
    for name in conditions:
        heights = [p["solves_by_condition"].get(name, 0) / p["runs"] for p in chosen]
        ax.bar(range(len(chosen)), heights, bottom=bottom, color=pc.condition_colour(name),
               label=name)
        bottom = [b + h for b, h in zip(bottom, heights)]
    ax.set_xticks(range(len(chosen)))
    ax.set_xticklabels([p["policy"] for p in chosen], rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("solves per flight (mean over seeds)")
    ax.set_title("Solves by deciding condition")
    ax.legend(loc="best", fontsize=7)
    pc.save(fig, out_dir, f"{prefix}_conditions", fmt, written)


def at_point(points, at):
    """Per policy, the point asked eps_o = `at` (or its only point)."""
    out = []
    for name in policies(points):
        pts = [p for p in points if p["policy"] == name]
        if len(pts) == 1 or at is None:
            out.append(pts[0] if len(pts) == 1 else pts[len(pts) // 2])
            continue
        out.append(min(pts, key=lambda p: abs((p["eps_o"] if p["eps_o"] is not None else 1e300)
                                              - at)))
    return out


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("cells", help="the suite's cells file (.jsonl)")
    parser.add_argument("--out", required=True, help="folder for the figures and curves.json")
    parser.add_argument("--prefix", default="triggers")
    parser.add_argument("--format", default="png", choices=["png", "pdf", "svg"])
    parser.add_argument("--family", default=None,
                        help="draw only the cells of this scenario family (default: pool them all, "
                             "as for a generated family)")
    parser.add_argument("--statistic", default="worst", choices=["worst", "median"],
                        help="the error of a point in the curve and the Pareto front: its worst "
                             "run (default) or its median run")
    parser.add_argument("--at", type=float, default=None,
                        help="eps_o of the point drawn in ecdf and conditions (default: the "
                             "judging centre threshold)")
    args = parser.parse_args()
    if args.at is not None and not (args.at > 0 and args.at < float("inf")):
        raise pc.BadInput(f"--at {args.at}: expected a threshold > 0 m")
    lines = read_lines(args.cells)
    families = sorted({line["family"] for line in lines})
    if args.family is None and len(families) > 1:
        print(f"note: pooling the cells of {len(families)} scenario families into each point "
              "(--family draws one)", file=sys.stderr)
    if args.family is not None:
        lines = [line for line in lines if line["family"] == args.family]
        if not lines:
            raise pc.BadInput(f"--family {args.family}: no such family in {args.cells} (there: "
                              f"{', '.join(families)})")
    points = points_of(lines)
    key = f"{args.statistic}_error"
    front = pareto(points, key)
    at = args.at if args.at is not None else points[0]["judge_m"]["centroid"]
    pc.make_out_dir(args.out)
    written = []
    curves = {"schema": CURVES_SCHEMA, "cells": os.path.abspath(args.cells),
              "points": [{k: v for k, v in p.items() if not k.startswith("_")} for p in points],
              "pareto_front": [{"policy": points[i]["policy"],
                                "configuration": points[i]["configuration"],
                                "median_solve_fraction": points[i]["median_solve_fraction"],
                                key: points[i][key]} for i in front]}
    write_text(args.out, f"{args.prefix}_curves.json", json.dumps(curves, indent=1) + "\n", written)
    write_text(args.out, f"{args.prefix}_table.md", table(points, front) + "\n", written)
    draw(points, front, key, args.out, args.prefix, args.format, at, written)
    pc.print_written(written)


def write_text(out_dir, name, text, written):
    """out_dir/name, through a temporary name so that no half-written file is left."""
    path = os.path.join(out_dir, name)
    temporary = os.path.join(out_dir, f".{name}.tmp")
    with open(temporary, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(temporary, path)
    written.append(path)


if __name__ == "__main__":
    pc.run_main(main)

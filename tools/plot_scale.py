#!/usr/bin/python3
"""The scaling study as one figure (an etdmpc.scale-result/2 file, or the older /1, written by
`etdmpc scale`; docs/scale-format.md).

Four panels against the number of UAVs N (log x), one line per controller of the study:

  wall time         seconds to fly the whole run (log y), with the flight duration as a dashed
                    "real time" line: below it the run was faster than real time;
  per-agent time    per_agent_instant_us, the thread time one agent costs at one update instant
                    (wall x threads used / (N x instants)), in microseconds (log y); flat means
                    linear scaling in N;
  solves per agent  the mean over the UAVs, with the number of instants (a solve at every
                    instant, as Algorithm 1 does) dotted;
  formation errors  the maximum over the steady window (from the scenario's
                    metrics.steady_after_s, 40 s) of the centroid error (solid) and of the
                    pairwise error (dashed), in metres (log y when every value is positive); a
                    flight that ends before its window has no point.

Usage: plot_scale.py RESULT.json --out FIGURE.png   (the extension picks png, pdf or svg)
Prints the path written. Exit code 2 with a one-line error on bad input; nothing is written then.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

SCHEMAS = ("etdmpc.scale-result/2", "etdmpc.scale-result/1")
FORMATS = ("png", "pdf", "svg")
# One colour per controller kind, the same in every scaling figure; labels beyond the three kinds
# (two event-triggered variants, say) take the next free colour.
CONTROLLER_COLOURS = {"event": "#1f77b4", "distributed": "#2ca02c", "centralized": "#d62728"}
SPARE_COLOURS = ["#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"]


def steady_error(row, key, steady_key, where):
    """The row's steady maximum of one error, NaN (no point drawn) when the flight had none."""
    value = pc.number(pc.field(row, key, where, dict), steady_key, f"{where}.{key}",
                      allow_null=True)
    return float("nan") if value is None else value


def read_result(path):
    """The rows grouped by label (in first-appearance order), each sorted by N, and the spec."""
    r = pc.load_json(path)
    if not isinstance(r, dict) or r.get("schema") not in SCHEMAS:
        schema = r.get("schema") if isinstance(r, dict) else None
        raise pc.BadInput(f"{path}: not an {SCHEMAS[0]} (or /1) file (schema: "
                          f"{schema if schema is not None else 'none'})")
    # /2 names the steady maximum "max_steady" (null without a steady window); /1 had
    # "max_after_40s" (0 then).
    steady_key = "max_steady" if r["schema"] == SCHEMAS[0] else "max_after_40s"
    spec = pc.field(r, "spec", path, dict)
    name = pc.field(spec, "name", path + ".spec", str)
    rows = pc.field(r, "rows", path, list)
    if not rows:
        raise pc.BadInput(f"{path}.rows: no runs to draw (was every row skipped?)")
    lines = {}
    for k, row in enumerate(rows):
        where = f"{path}.rows[{k}]"
        agents = pc.field(row, "agents", where, int)
        if agents < 1:
            raise pc.BadInput(f"{where}.agents: expected N >= 1, got {agents}")
        label = pc.field(row, "label", where, str)
        entry = {
            "agents": agents,
            "controller": pc.field(row, "controller", where, str),
            "wall": pc.number(row, "wall_seconds", where),
            "duration": pc.number(row, "duration_s", where),
            "instants": pc.field(row, "instants", where, int),
            "per_agent_us": pc.number(row, "per_agent_instant_us", where),
            "solves": pc.number(row, "solves_per_agent_mean", where),
            "centroid": steady_error(row, "centroid_error_m", steady_key, where),
            "pairwise": steady_error(row, "pairwise_error_m", steady_key, where),
        }
        lines.setdefault(label, []).append(entry)
    for label, entries in lines.items():
        entries.sort(key=lambda e: e["agents"])
        seen = [e["agents"] for e in entries]
        if len(set(seen)) != len(seen):
            raise pc.BadInput(f"{path}.rows: controller \"{label}\" has two rows for one N")
    return {"name": name, "lines": lines, "machine": r.get("machine", {}),
            "threads": r.get("threads"), "solver": r.get("solver", {})}


def colours_of(lines):
    out, spare = {}, iter(SPARE_COLOURS * 4)
    used = set()
    for label, entries in lines.items():
        colour = CONTROLLER_COLOURS.get(entries[0]["controller"])
        if colour is None or colour in used:
            colour = next(spare)
        used.add(colour)
        out[label] = colour
    return out


def figure(plt, study):
    import matplotlib.ticker as ticker
    lines = study["lines"]
    colours = colours_of(lines)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    (wall, per_agent), (solves, errors) = axes
    all_n = sorted({e["agents"] for entries in lines.values() for e in entries})
    durations = sorted({e["duration"] for entries in lines.values() for e in entries})
    instants = sorted({e["instants"] for entries in lines.values() for e in entries})
    drawn_errors = [e[k] for entries in lines.values() for e in entries
                    for k in ("centroid", "pairwise") if e[k] == e[k]]  # NaN: no point
    positive_errors = bool(drawn_errors) and all(x > 0 for x in drawn_errors)
    for label, entries in lines.items():
        n = [e["agents"] for e in entries]
        style = {"color": colours[label], "marker": "o", "markersize": 4}
        wall.plot(n, [e["wall"] for e in entries], label=label, **style)
        per_agent.plot(n, [e["per_agent_us"] for e in entries], label=label, **style)
        solves.plot(n, [e["solves"] for e in entries], label=label, **style)
        errors.plot(n, [e["centroid"] for e in entries], label=f"{label} centroid", **style)
        errors.plot(n, [e["pairwise"] for e in entries], label=f"{label} pairwise",
                    linestyle="--", **style)
    for d in durations:
        wall.axhline(d, color="black", linestyle="--", linewidth=1,
                     label=f"real time ({d:g} s flight)")
    for k in instants:
        solves.axhline(k, color="grey", linestyle=":", linewidth=1,
                       label=f"every instant ({k})")
    wall.set_yscale("log")
    per_agent.set_yscale("log")
    if positive_errors:
        errors.set_yscale("log")
    else:
        errors.set_ylim(bottom=0)
    solves.set_ylim(bottom=0)
    wall.set_title("wall time per run")
    wall.set_ylabel("s")
    per_agent.set_title("time per agent and instant (wall × threads used / (N × instants))")
    per_agent.set_ylabel("µs")
    solves.set_title("solves per agent (mean)")
    solves.set_ylabel("solves")
    errors.set_title("formation errors, maximum over the steady window"
                     + ("" if drawn_errors else " (no flight reached it)"))
    errors.set_ylabel("m (solid: centroid, dashed: pairwise)")
    if not drawn_errors:  # an empty panel still needs an x range for its log scale
        errors.set_xlim(min(all_n) / 1.2, max(all_n) * 1.2)
        errors.text(0.5, 0.5, "no flight reached its steady window", transform=errors.transAxes,
                    ha="center", va="center", color="grey")
    for ax in (wall, per_agent, solves, errors):
        ax.set_xscale("log")
        ax.set_xlabel("UAVs N")
        ax.set_xticks(all_n)
        ax.set_xticklabels([str(v) for v in all_n])
        ax.xaxis.set_minor_formatter(ticker.NullFormatter())
        ax.legend(loc="best")
    solver = study["solver"]
    solver_text = solver.get("backend", "?") if isinstance(solver, dict) else "?"
    if isinstance(solver, dict) and "particles" in solver and "iterations" in solver:
        solver_text += f" {solver['particles']}×{solver['iterations']}"
    machine = study["machine"].get("cpu", "") if isinstance(study["machine"], dict) else ""
    fig.suptitle(f"Scaling study {study['name']}: solver {solver_text}, "
                 f"{study['threads']} thread(s)" + (f"; {machine}" if machine else ""))
    fig.tight_layout()
    return fig


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("result", metavar="RESULT.json",
                        help="etdmpc.scale-result/2 (or /1) file (results/scale-<name>.json)")
    parser.add_argument("--out", required=True, metavar="FIGURE.png",
                        help="the figure file (folder created if missing); png, pdf or svg")
    args = parser.parse_args()

    fmt = os.path.splitext(args.out)[1].lstrip(".")
    if fmt not in FORMATS:
        raise pc.BadInput(f"--out {args.out}: expected a file name ending in "
                          + ", ".join("." + f for f in FORMATS))
    if os.path.isdir(args.out):
        raise pc.BadInput(f"--out {args.out}: is a folder; expected a file name")
    study = read_result(args.result)
    plt = pc.pyplot()
    folder = os.path.dirname(args.out) or "."
    pc.make_out_dir(folder)
    stem = os.path.splitext(os.path.basename(args.out))[0]
    written = []
    pc.save(figure(plt, study), folder, stem, fmt, written)
    pc.print_written(written)


if __name__ == "__main__":
    pc.run_main(main)

#!/usr/bin/python3
"""Runtime-to-target ECDFs of a backend comparison (an etdmpc.compare/1 result, written by
`etdmpc compare SPEC --out FILE`; docs/compare-format.md), in the style of COCO's runtime
distributions.

For each target gap g in the result's "targets" and each backend: the fraction of all its
(problem, seed) runs that came within g of the best known cost, against the effort each run
needed to get there (its to_target[k]: the evaluations and the seconds at which its best
feasible cost first came within g). One panel per target, one line per backend, log x. A run
that never reached g (or ended infeasible) counts in the denominator only, so a curve's height
at the right end is the fraction of that backend's runs that reached g. Two figures:

  OUT/PREFIX_ecdf_evaluations.FORMAT   x = cost evaluations (the budget is marked)
  OUT/PREFIX_ecdf_seconds.FORMAT       x = seconds since the solve began

PREFIX defaults to the comparison's name. Exit code 2 with a one-line error on bad input;
nothing is written then.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

np = pc.numpy_module()

SCHEMA = "etdmpc.compare/1"
MEASURES = [("evaluations", "cost evaluations until within the target"),
            ("seconds", "time until within the target")]
# 10 colours x 3 line styles: distinct for up to 30 backends, the same backend alike in every
# panel and both figures.
BACKEND_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                   "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]
BACKEND_STYLES = ["-", "--", "-."]


def read_compare(path):
    r = pc.load_json(path)
    if not isinstance(r, dict) or r.get("schema") != SCHEMA:
        schema = r.get("schema") if isinstance(r, dict) else None
        raise pc.BadInput(f"{path}: not an {SCHEMA} result (schema: "
                          f"{schema if schema is not None else 'none'})")
    targets = pc.field(r, "targets", path, list)
    if not targets:
        raise pc.BadInput(f"{path}.targets: empty; no runtime to target to plot")
    for k in range(len(targets)):
        pc.number({"t": targets[k]}, "t", f"{path}.targets[{k}]")
    backends = pc.field(r, "backends", path, list)
    if not backends:
        raise pc.BadInput(f"{path}.backends: empty; nothing to plot")
    out = []
    problems = set()
    for b, backend in enumerate(backends):
        w = f"{path}.backends[{b}]"
        label = pc.field(backend, "label", w, str)
        reached = {m: [[] for _ in targets] for m, _ in MEASURES}
        runs = 0
        for p, problem in enumerate(pc.field(backend, "problems", w, list)):
            wp = f"{w}.problems[{p}]"
            problems.add(pc.field(problem, "problem", wp, str))
            for s, run in enumerate(pc.field(problem, "runs", wp, list)):
                ws = f"{wp}.runs[{s}]"
                hits = pc.field(run, "to_target", ws, list)
                if len(hits) != len(targets):
                    raise pc.BadInput(f"{ws}.to_target: {len(hits)} entries for "
                                      f"{len(targets)} targets")
                runs += 1
                for k, hit in enumerate(hits):
                    if hit is None:
                        continue
                    for m, _ in MEASURES:
                        reached[m][k].append(pc.number(hit, m, f"{ws}.to_target[{k}]"))
        out.append({"label": label, "runs": runs, "reached": reached})
    if all(b["runs"] == 0 for b in out):
        raise pc.BadInput(f"{path}: no runs in any backend; nothing to plot")
    budget = r.get("budget") if isinstance(r.get("budget"), dict) else {}
    return {"name": str(r.get("name", "compare")), "targets": [float(t) for t in targets],
            "backends": out, "problems": len(problems), "seeds": r.get("seeds"),
            "budget": budget, "start": r.get("start")}


def ecdf_points(values, runs, x_right):
    """Step curve (x, y) of the fraction of `runs` that reached the target by effort x, from the
    first hit to x_right."""
    v = np.sort(np.asarray(values, float))
    if runs == 0 or v.size == 0:
        return np.array([]), np.array([])
    y = np.arange(1, v.size + 1) / runs
    x = np.concatenate([[v[0]], v, [max(x_right, v[-1])]])
    return x, np.concatenate([[0.0], y, [y[-1]]])


def figure_ecdf(plt, result, measure, axis_label):
    targets = result["targets"]
    fig, axes = plt.subplots(1, len(targets), figsize=(4.6 * len(targets) + 3.4, 4.9),
                             sharey=True, squeeze=False)
    axes = axes[0]
    values = [x for b in result["backends"] for per_target in b["reached"][measure]
              for x in per_target if x > 0]
    budget = result["budget"].get("evaluations") if measure == "evaluations" else None
    budget = budget if isinstance(budget, (int, float)) and budget > 0 else None
    low = min(values) if values else 1.0
    high = max(values + ([budget] if budget else [])) if values or budget else 10.0
    low = min(low, high / 10.0)
    x_right = high * 1.5
    for k, (ax, target) in enumerate(zip(axes, targets)):
        for b, backend in enumerate(result["backends"]):
            # Efforts of 0 (reached at the start point) are drawn at the left edge of the axis.
            hits = [max(x, low) for x in backend["reached"][measure][k]]
            x, y = ecdf_points(hits, backend["runs"], x_right)
            colour = BACKEND_COLOURS[b % len(BACKEND_COLOURS)]
            ls = BACKEND_STYLES[(b // len(BACKEND_COLOURS)) % len(BACKEND_STYLES)]
            label = backend["label"] if k == 0 else None
            if x.size:
                ax.step(x, y, where="post", color=colour, linestyle=ls, linewidth=1.6,
                        label=label)
                ax.plot([x[-1]], [y[-1]], marker="o", markersize=3, color=colour)
            else:  # reached by no run: a flat line at 0, so that the legend lists it
                ax.plot([low, x_right], [0, 0], color=colour, linestyle=ls, linewidth=1.6,
                        label=label)
        if budget:
            ax.axvline(budget, color="#555555", linestyle=":", linewidth=1.0,
                       label=f"budget {budget:g}" if k == 0 else None)
        ax.set_xscale("log")
        ax.set_xlim(low / 1.5, x_right)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"target gap {target:g}", fontsize=10)
        ax.set_xlabel(axis_label + (" (s)" if measure == "seconds" else ""))
    axes[0].set_ylabel("fraction of (problem, seed) runs reached")
    fig.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), title="backend")
    runs = max(b["runs"] for b in result["backends"])
    seeds = result["seeds"]
    n_seeds = len(seeds) if isinstance(seeds, list) else seeds
    budget_text = ", ".join(f"{k} {v:g}" for k, v in result["budget"].items()
                            if isinstance(v, (int, float)) and v > 0)
    fig.suptitle(f"Runtime to target gap, ECDF over (problem, seed) runs: {result['name']} — "
                 f"{result['problems']} problems × {n_seeds} seed{'s' if n_seeds != 1 else ''} = "
                 f"{runs} runs per backend, "
                 f"budget {budget_text or '?'}, start {result['start'] or '?'}",
                 x=0.01, ha="left", fontsize=11)
    fig.tight_layout()
    return fig


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("compare", metavar="COMPARE.json",
                        help="etdmpc.compare/1 result (etdmpc compare SPEC --out FILE)")
    pc.add_figure_arguments(parser, "the comparison's name")
    args = parser.parse_args()

    result = read_compare(args.compare)
    prefix = pc.safe_stem(args.prefix or result["name"])
    plt = pc.pyplot()
    pc.make_out_dir(args.out)
    written = []
    for measure, axis_label in MEASURES:
        pc.save(figure_ecdf(plt, result, measure, axis_label), args.out,
                f"{prefix}_ecdf_{measure}", args.format, written)
    pc.print_written(written)


if __name__ == "__main__":
    pc.run_main(main)

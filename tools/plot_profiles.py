#!/usr/bin/python3
"""Performance profiles (Dolan and Moré, 2002) and data profiles (Moré and Wild, 2009) of a
backend comparison (an etdmpc.compare/1 result, written by `etdmpc compare SPEC --out FILE`;
docs/compare-format.md, "Profiles").

An instance is one (problem, seed) run: each backend solved every problem once per seed.

Performance profile: for each instance p and backend s, the cost t_ps is the run's solve time
(seconds) or its evaluations when the run succeeded (feasible and gap <= the result's
success_gap, the gap being the result's "gap": normalised or relative), else infinity. The ratio r_ps = t_ps / min_s t_ps (infinity for a failure, and for
every backend on an instance that none solved); the profile rho_s(tau) is the fraction of
instances with r_ps <= tau, drawn against log2(tau). rho_s(1) is how often s was the fastest,
the right end how often it succeeded at all.

Data profile: t_ps is the number of evaluations the run needed to pass a convergence test, in
simplex gradients, i.e. divided by n_p + 1 (n_p the problem's dimension); d_s(alpha) is the
fraction of instances with t_ps <= alpha. Two tests:
  Moré and Wild's f(x) <= f_L + tau (f(x0) - f_L), f_L the reference (best known) cost, f(x0)
  the start's cost, for each tau in the result's data_profile_tolerances (the run's
  to_convergence); and the gap test gap <= g for each target g in the result's targets (the
  run's to_target).

Three figures:
  OUT/PREFIX_performance_profiles.FORMAT   time and evaluations
  OUT/PREFIX_data_profiles.FORMAT          one panel per tolerance tau
  OUT/PREFIX_data_profiles_gap.FORMAT      one panel per target gap

PREFIX defaults to the comparison's name. Exit code 2 with a one-line error on bad input;
nothing is written then. The arithmetic (performance_ratios, performance_profile,
data_profile) needs no matplotlib and is tested on its own (tests/tools/profiles_test.py).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

SCHEMA = "etdmpc.compare/1"
INF = math.inf
BACKEND_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                   "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"]
BACKEND_STYLES = ["-", "--", "-."]


# ---- arithmetic --------------------------------------------------------------------------------

def performance_ratios(costs):
    """{backend: [t_p]} (one entry per instance, INF for a failure; the same instances in the same
    order for every backend) -> {backend: [r_p]}, r_p = t_p / min over backends of t_p. An
    instance no backend solved gives INF to all; a best cost of 0 gives 1 to the backends at 0
    and INF to the others."""
    backends = list(costs)
    if not backends:
        return {}
    n = len(costs[backends[0]])
    if any(len(costs[b]) != n for b in backends):
        raise ValueError("every backend needs one cost per instance")
    ratios = {b: [] for b in backends}
    for p in range(n):
        best = min(costs[b][p] for b in backends)
        for b in backends:
            t = costs[b][p]
            if t == INF or best == INF:
                r = INF
            elif t == best:
                r = 1.0
            elif best == 0:
                r = INF
            else:
                r = t / best
            ratios[b].append(r)
    return ratios


def performance_profile(ratios, taus):
    """{backend: [rho(tau) for tau in taus]}, rho(tau) = |{p : r_p <= tau}| / (number of
    instances)."""
    out = {}
    for b, r in ratios.items():
        n = len(r)
        out[b] = [sum(1 for x in r if x <= tau) / n if n else 0.0 for tau in taus]
    return out


def data_profile(evaluations, dimensions, alphas):
    """{backend: [t_p]} (evaluations to pass the test, INF or None: never) and [n_p] per instance
    -> {backend: [d(alpha) for alpha in alphas]}, d(alpha) = |{p : t_p / (n_p + 1) <= alpha}| /
    (number of instances)."""
    out = {}
    for b, t in evaluations.items():
        if len(t) != len(dimensions):
            raise ValueError("one dimension per instance")
        scaled = [INF if x is None or x == INF else x / (n + 1) for x, n in zip(t, dimensions)]
        count = len(scaled)
        out[b] = [sum(1 for x in scaled if x <= a) / count if count else 0.0 for a in alphas]
    return out


# ---- input -------------------------------------------------------------------------------------

def read_compare(path):
    """The instances of a compare result: per backend, per (problem, seed) in a common order,
    the solve time, evaluations (INF unless the run succeeded), evaluations to each tolerance
    and to each target (None: never), and each instance's dimension."""
    r = pc.load_json(path)
    if not isinstance(r, dict) or r.get("schema") != SCHEMA:
        schema = r.get("schema") if isinstance(r, dict) else None
        raise pc.BadInput(f"{path}: not an {SCHEMA} result (schema: "
                          f"{schema if schema is not None else 'none'})")
    success_gap = pc.number(r, "success_gap", path)
    targets = [float(t) for t in pc.field(r, "targets", path, list)]
    if "data_profile_tolerances" not in r:
        raise pc.BadInput(f"{path}.data_profile_tolerances: missing (a result written before "
                          "data profiles existed; run etdmpc compare again)")
    tolerances = [float(t) for t in pc.field(r, "data_profile_tolerances", path, list)]
    # The gap success measures (etdmpc compare's "gap"; results written before it: relative). A
    # problem whose normalised gap is undefined is measured by its relative gap, as compare does.
    measure = r.get("gap", "relative")
    if measure not in ("relative", "normalised"):
        raise pc.BadInput(f"{path}.gap: expected \"normalised\" or \"relative\", got {measure!r}")
    dims, normalised = {}, {}
    for k, p in enumerate(pc.field(r, "problems", path, list)):
        w = f"{path}.problems[{k}]"
        name = pc.field(p, "name", w, str)
        dims[name] = int(pc.number(p, "dimension", w))
        normalised[name] = measure == "normalised" and p.get("normalised_gap_defined", True)
    backends = pc.field(r, "backends", path, list)
    if not backends:
        raise pc.BadInput(f"{path}.backends: empty; nothing to plot")
    out = {"name": str(r.get("name", "compare")), "targets": targets, "tolerances": tolerances,
           "success_gap": success_gap, "backends": [], "instances": None, "dimensions": None}
    for b, backend in enumerate(backends):
        w = f"{path}.backends[{b}]"
        label = pc.field(backend, "label", w, str)
        cols = {"seconds": {}, "evaluations": {}, "tolerance": {}, "target": {}}
        for p, problem in enumerate(pc.field(backend, "problems", w, list)):
            wp = f"{w}.problems[{p}]"
            name = pc.field(problem, "problem", wp, str)
            if name not in dims:
                raise pc.BadInput(f"{wp}.problem: {name} is not in {path}.problems")
            for s, run in enumerate(pc.field(problem, "runs", wp, list)):
                ws = f"{wp}.runs[{s}]"
                key = (name, run.get("seed", s))
                gap = pc.number(run, "normalised_gap" if normalised[name] else "gap", ws,
                                allow_null=True)
                ok = gap is not None and gap <= success_gap
                cols["seconds"][key] = pc.number(run, "seconds", ws) if ok else INF
                cols["evaluations"][key] = pc.number(run, "evaluations", ws) if ok else INF
                conv = pc.field(run, "to_convergence", ws, list)
                hits = pc.field(run, "to_target", ws, list)
                if len(conv) != len(tolerances) or len(hits) != len(targets):
                    raise pc.BadInput(f"{ws}: to_convergence / to_target do not match the "
                                      "result's tolerances / targets")
                cols["tolerance"][key] = [INF if x is None else float(x) for x in conv]
                cols["target"][key] = [INF if h is None else
                                       pc.number(h, "evaluations", f"{ws}.to_target")
                                       for h in hits]
        keys = sorted(cols["seconds"], key=lambda k: (k[0], str(k[1])))
        if out["instances"] is None:
            out["instances"] = keys
            out["dimensions"] = [dims[k[0]] for k in keys]
        elif keys != out["instances"]:
            raise pc.BadInput(f"{w}: its (problem, seed) runs differ from the first backend's")
        out["backends"].append({"label": label, **{m: [cols[m][k] for k in keys] for m in cols}})
    if not out["instances"]:
        raise pc.BadInput(f"{path}: no runs; nothing to plot")
    return out


# ---- figures -----------------------------------------------------------------------------------

def style(b):
    return (BACKEND_COLOURS[b % len(BACKEND_COLOURS)],
            BACKEND_STYLES[(b // len(BACKEND_COLOURS)) % len(BACKEND_STYLES)])


def figure_performance(plt, data):
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 4.9), sharey=True)
    for ax, measure, title in zip(axes, ["seconds", "evaluations"],
                                  ["solve time", "evaluations"]):
        ratios = performance_ratios({b["label"]: b[measure] for b in data["backends"]})
        finite = [x for r in ratios.values() for x in r if x != INF]
        top = max(finite + [1.0]) * 2.0
        taus = sorted(set([1.0, top] + finite))
        profile = performance_profile(ratios, taus)
        for b, backend in enumerate(data["backends"]):
            colour, ls = style(b)
            ax.step([math.log2(t) for t in taus], profile[backend["label"]], where="post",
                    color=colour, linestyle=ls, linewidth=1.6, label=backend["label"])
        ax.set_xlim(0, math.log2(top))
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(f"log2 τ ({title} / best {title} on the instance)")
        ax.set_title(f"performance profile: {title}", fontsize=10)
    axes[0].set_ylabel("fraction of (problem, seed) instances with ratio ≤ τ")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="center left",
               bbox_to_anchor=(1.0, 0.5), title="backend")
    fig.suptitle(f"Dolan–Moré performance profiles: {data['name']} — "
                 f"{len(data['instances'])} instances; a failure (infeasible or gap > "
                 f"{data['success_gap']:g}) never counts", x=0.01, ha="left", fontsize=11)
    fig.tight_layout()
    return fig


def figure_data(plt, data, measure, levels, title):
    fig, axes = plt.subplots(1, len(levels), figsize=(4.6 * len(levels) + 3.4, 4.9),
                             sharey=True, squeeze=False)
    axes = axes[0]
    dims = data["dimensions"]
    scaled = [x / (n + 1) for b in data["backends"] for row in b[measure]
              for x, n in zip(row, dims) if x != INF]
    right = max(scaled + [1.0]) * 1.5
    alphas = sorted(set([0.0, right] + scaled))
    for k, (ax, level) in enumerate(zip(axes, levels)):
        profile = data_profile({b["label"]: [row[k] for row in b[measure]]
                                for b in data["backends"]}, dims, alphas)
        for b, backend in enumerate(data["backends"]):
            colour, ls = style(b)
            ax.step(alphas, profile[backend["label"]], where="post", color=colour,
                    linestyle=ls, linewidth=1.6, label=backend["label"] if k == 0 else None)
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlim(0, right)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(title(level), fontsize=10)
        ax.set_xlabel("κ: evaluations / (n + 1), simplex gradients")
    axes[0].set_ylabel("fraction of instances passed within κ")
    fig.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), title="backend")
    fig.suptitle(f"Moré–Wild data profiles: {data['name']} — {len(data['instances'])} "
                 "(problem, seed) instances", x=0.01, ha="left", fontsize=11)
    fig.tight_layout()
    return fig


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("compare", metavar="COMPARE.json",
                        help="etdmpc.compare/1 result (etdmpc compare SPEC --out FILE)")
    pc.add_figure_arguments(parser, "the comparison's name")
    args = parser.parse_args()

    data = read_compare(args.compare)
    prefix = pc.safe_stem(args.prefix or data["name"])
    plt = pc.pyplot()
    pc.make_out_dir(args.out)
    written = []
    pc.save(figure_performance(plt, data), args.out, f"{prefix}_performance_profiles",
            args.format, written)
    pc.save(figure_data(plt, data, "tolerance", data["tolerances"],
                        lambda t: f"f ≤ f_L + τ (f(x0) − f_L), τ = {t:g}"),
            args.out, f"{prefix}_data_profiles", args.format, written)
    pc.save(figure_data(plt, data, "target", data["targets"],
                        lambda g: f"gap ≤ {g:g}"),
            args.out, f"{prefix}_data_profiles_gap", args.format, written)
    pc.print_written(written)


if __name__ == "__main__":
    pc.run_main(main)

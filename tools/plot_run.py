#!/usr/bin/python3
"""Figures of closed-loop runs: etdmpc.run/2 records (and the older etdmpc.run/1), written by
`etdmpc run` or `etdmpc reproduce`.

For each record (or, with --overlay, for all records together, one line style per record as in
the paper: solid, dashed, dotted) it writes five figures:

  tracks     ground tracks of every UAV, the reference trajectory p_O^d(t), the formation
             centroid, formation snapshots and the no-fly zones (radius R filled, d_safe dashed)
             -- the paper's Figs. 11, 16, 21
  centroid   centroid error ||(1/N) sum_i p_i - p_O^d(t)|| over time, with eps_O when the
             trigger has one (E4) -- Figs. 12, 18
  pairwise   per topology edge (i, j): distance ||p_i - p_j|| beside ||p_ij^d||, and the
             relative-position error ||p_i - p_j - p_ij^d|| with eps_p when the trigger has one
             (E3) -- Figs. 13, 17, 22
  events     the solve instants of every UAV, coloured by the condition that fired first, and
             each UAV's cost over time -- Figs. 14, 19, 23
  controls   controls (a, omega) with their limits and states (v, theta) per UAV
             -- Figs. 15, 20, 24

Errors are computed from the record's scenario block exactly as mpc/run_summary.cpp does (slots
from desired_offsets, reference line or polyline, sampled at the recorded update instants), over
the scenario's steady window (metrics.steady_after_s; 40 s in etdmpc.run/1 records, which had no
metrics block).

Files: OUT/PREFIX_KIND.FORMAT, where PREFIX is the record's file name without .json (or --prefix,
or "overlay" with --overlay). --paper-figures tracks=11,centroid=12 names them
OUT/fig11_PREFIX_tracks.FORMAT, ... and cites the paper's figure in the title.

`etdmpc reproduce --figures DIR` draws the paper's figures with this script:
  Example 1, eO=20 ep=30 (Table 3)  -> Figs. 11-15  fig11_example1_tracks.png ... fig15_*
  Example 2, dk=1 (Table 4)         -> Figs. 16-20  (16 tracks, 17 pairwise, 18 centroid, ...)
  Example 3, d_safe=1200 (Table 5)  -> Figs. 21-24  (no centroid figure in the paper)
and, as the paper's figures do, the variants overlaid (--overlay): Example 1 traditional /
eO=20 ep=30 / eO=40 ep=50, Example 2 traditional / dk=1 / dk=3, Example 3 d_safe=1200 / 1800,
as figN_exampleK-variants_KIND.png.

Exit code 2 with a one-line error on bad input; nothing is written then.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402

np = pc.numpy_module()

KINDS = ["tracks", "centroid", "pairwise", "events", "controls"]
SCHEMAS = ("etdmpc.run/2", "etdmpc.run/1")
STEADY_AFTER_S_V1 = 40.0  # etdmpc.run/1 records: the window was fixed ("max_after_40s")

# Edge colours (not the UAV colours: an edge belongs to two UAVs).
EDGE_COLOURS = ["#333333", "#e6a100", "#8a2be2", "#00a3a3", "#a0522d", "#ff1493"]


class Run:
    """One record, read and checked, with its derived time series."""

    def __init__(self, path, record, label):
        self.path = path
        self.label = label
        where = path
        if not isinstance(record, dict) or record.get("schema") not in SCHEMAS:
            schema = record.get("schema") if isinstance(record, dict) else None
            raise pc.BadInput(f"{path}: not an etdmpc.run/2 (or /1) record (schema: "
                              f"{schema if schema is not None else 'none'})")
        self.schema = record["schema"]
        scenario = pc.field(record, "scenario", where, dict)
        if self.schema == "etdmpc.run/1":
            self.steady_after = STEADY_AFTER_S_V1
        else:
            metrics = pc.field(scenario, "metrics", where + ".scenario", dict)
            self.steady_after = pc.number(metrics, "steady_after_s", where + ".scenario.metrics")
        self.name = pc.field(scenario, "name", where + ".scenario", str)
        self.controller = pc.field(record, "controller", where, str)
        self.trigger = pc.field(record, "trigger", where, dict)
        self.solver = pc.field(record, "solver", where, dict)
        self.seed = record.get("seed")
        self.read_scenario(scenario, where + ".scenario")
        self.read_agents(pc.field(record, "agents", where, list), where + ".agents")
        self.compute_errors()

    # --- reading ------------------------------------------------------------------------------

    def read_scenario(self, s, where):
        agents = pc.field(s, "agents", where, list)
        self.ids = []
        self.neighbors = {}
        for k, a in enumerate(agents):
            w = f"{where}.agents[{k}]"
            agent_id = pc.field(a, "id", w, int)
            self.ids.append(agent_id)
            self.neighbors[agent_id] = pc.field(a, "neighbors", w, list)
        offsets = {}
        for k, o in enumerate(pc.field(s, "desired_offsets", where, list)):
            w = f"{where}.desired_offsets[{k}]"
            p = pc.field(o, "p_ij", w, list)
            if len(p) != 2:
                raise pc.BadInput(f"{w}.p_ij: expected [x, y]")
            offsets[(pc.field(o, "i", w, int), pc.field(o, "j", w, int))] = np.array(p, float)
        # Topology edges as mpc/run_record.cpp walks them (scenario.edges(): i before j in agent
        # order), and the other desired offsets (non-neighbours, e.g. p_13 in the paper).
        order = {agent_id: k for k, agent_id in enumerate(self.ids)}
        self.edges, self.other_pairs = [], []
        for (i, j), p in offsets.items():
            if i not in order or j not in order:
                raise pc.BadInput(f"{where}.desired_offsets: offset ({i}, {j}) names an unknown id")
            a, b, p_ab = (i, j, p) if order[i] < order[j] else (j, i, -p)
            is_edge = b in self.neighbors[a]
            (self.edges if is_edge else self.other_pairs).append((a, b, p_ab))
        self.edges.sort(key=lambda e: (order[e[0]], order[e[1]]))
        self.other_pairs.sort(key=lambda e: (order[e[0]], order[e[1]]))
        self.reference = pc.field(s, "reference", where, dict)
        kind = pc.field(self.reference, "type", where + ".reference", str)
        if kind not in ("line", "polyline"):
            raise pc.BadInput(f"{where}.reference.type: unknown type \"{kind}\"")
        self.zones = []
        for k, z in enumerate(s.get("zones") or []):
            w = f"{where}.zones[{k}]"
            centre = pc.field(z, "center", w, list)
            self.zones.append((np.array(centre, float), pc.number(z, "radius", w),
                               pc.number(z, "d_safe", w)))
        limits = pc.field(s, "limits", where, dict)
        self.limits = {k: pc.number(limits, k, where + ".limits")
                       for k in ("a_max", "omega_max", "v_min", "v_max")}
        self.delta = pc.number(pc.field(s, "timing", where, dict), "update_period_s",
                               where + ".timing")

    def read_agents(self, agents, where):
        if len(agents) != len(self.ids) or not agents:
            raise pc.BadInput(f"{where}: {len(agents)} agents, the scenario has {len(self.ids)}")
        self.t = None
        self.states, self.controls, self.solved, self.first_fired, self.cost = [], [], [], [], []
        for k, agent in enumerate(agents):
            w = f"{where}[{k}]"
            if pc.field(agent, "id", w, int) != self.ids[k]:
                raise pc.BadInput(f"{w}.id: {agent['id']}, the scenario's agent {k} is "
                                  f"{self.ids[k]}")
            steps = pc.field(agent, "steps", w, list)
            if not steps:
                raise pc.BadInput(f"{w}.steps: empty")
            try:
                t = np.array([s["t"] for s in steps], float)
                self.states.append(np.array([s["state"] for s in steps], float).reshape(-1, 4))
                self.controls.append(np.array([s["control"] for s in steps], float).reshape(-1, 2))
                self.solved.append(np.array([bool(s["solved"]) for s in steps]))
                # The condition that decided is the first that fired (mpc/trigger.cpp).
                self.first_fired.append([(s["fired"][0] if s["solved"] and s["fired"] else None)
                                         for s in steps])
                self.cost.append(np.array([s["cost"] for s in steps], float))
            except (KeyError, TypeError, ValueError, IndexError) as e:
                raise pc.BadInput(f"{w}.steps: each step needs t, state [px, py, theta, v], "
                                  f"control [a, omega], solved, fired, cost ({e!r})")
            if self.t is None:
                self.t = t
            elif len(t) != len(self.t) or np.any(np.abs(t - self.t) > 1e-9):
                raise pc.BadInput(f"{w}.steps: instants differ from agent 0's")

    # --- derived quantities (mpc/run_record.cpp, formation_errors) -----------------------------

    def reference_position(self, t):
        r = self.reference
        if r["type"] == "line":
            start = np.array(r["start"], float)
            velocity = np.array(r["velocity"], float)
            return start[None, :] + np.outer(t, velocity)
        wp = r["waypoints"]
        times = np.array([w["t"] for w in wp], float)
        points = np.array([w["p"] for w in wp], float)
        if len(times) == 1:
            return np.repeat(points, len(t), axis=0)
        # The segment holding t; before the first and after the last waypoint the first and last
        # segments are extended (problems/reference_trajectory.cpp).
        seg = np.searchsorted(times[1:-1], t, side="right")
        a, b = seg, seg + 1
        u = (t - times[a]) / (times[b] - times[a])
        return points[a] + u[:, None] * (points[b] - points[a])

    def position(self, agent_id):
        return self.states[self.ids.index(agent_id)][:, :2]

    def compute_errors(self):
        positions = np.stack([s[:, :2] for s in self.states])  # agent, instant, xy
        self.centroid = positions.mean(axis=0)
        self.p_ref = self.reference_position(self.t)
        self.centroid_error = np.linalg.norm(self.centroid - self.p_ref, axis=1)
        self.edge_distance, self.edge_error = [], []
        for a, b, p_ab in self.edges + self.other_pairs:
            rel = self.position(a) - self.position(b)
            self.edge_distance.append(np.linalg.norm(rel, axis=1))
            self.edge_error.append(np.linalg.norm(rel - p_ab[None, :], axis=1))
        n = len(self.edges)
        self.pairwise_error = (np.max(np.stack(self.edge_error[:n]), axis=0) if n
                               else np.zeros_like(self.t))

    def has_steady_window(self):
        return bool(np.any(self.t >= self.steady_after - 1e-9))

    def summary_errors(self):
        """The steady maximum and the final error, named as the record's summary names them
        (etdmpc.run/2: "max_steady", None without a steady window; etdmpc.run/1:
        "max_after_40s", 0 then)."""
        steady = self.t >= self.steady_after - 1e-9

        def pick(e):
            if self.schema == "etdmpc.run/1":
                return {"max_after_40s": float(e[steady].max()) if steady.any() else 0.0,
                        "final": float(e[-1])}
            return {"max_steady": float(e[steady].max()) if steady.any() else None,
                    "final": float(e[-1])}
        return {"centroid_error_m": pick(self.centroid_error),
                "pairwise_error_m": pick(self.pairwise_error)}

    # --- words ---------------------------------------------------------------------------------

    def threshold(self, key):
        value = self.trigger.get(key)
        return float(value) if isinstance(value, (int, float)) else None

    def trigger_text(self):
        if self.trigger.get("policy") != "event":
            return "time-triggered"
        parts = []
        for key, symbol, unit in (("eps_o", r"$\varepsilon_O$", " m"),
                                  ("eps_p", r"$\varepsilon_p$", " m"), ("eta", r"$\eta$", ""),
                                  ("delta_k", r"$\Delta k$", "")):
            if key in self.trigger:
                parts.append(f"{symbol}={self.trigger[key]:g}{unit}")
        conditions = ",".join(self.trigger.get("conditions", []))
        return f"event {conditions}" + (f" ({', '.join(parts)})" if parts else "")

    def solver_text(self):
        backend = str(self.solver.get("backend", "?"))
        if backend == "pso" and "particles" in self.solver:
            return f"PSO {self.solver['particles']}×{self.solver.get('iterations', '?')}"
        algorithm = self.solver.get("algorithm")
        return backend + (f" {algorithm}" if algorithm else "")

    def description(self):
        seed = f", seed {self.seed}" if self.seed is not None else ""
        return (f"{self.name}: {self.controller} controller, {self.trigger_text()}, "
                f"{self.solver_text()}{seed}")


# --- figures ---------------------------------------------------------------------------------


def title(runs, what, figure_number):
    cite = f" (cf. the paper's Fig. {figure_number})" if figure_number else ""
    if len(runs) == 1:
        return f"{what}{cite}\n{runs[0].description()}"
    scenarios = ", ".join(dict.fromkeys(r.name.split("/", 1)[0] for r in runs))
    lines = [f"{what}: {scenarios}{cite}"]
    lines += [f"{STYLE_NAMES[k % len(STYLE_NAMES)]}: {r.label} ({r.controller}, "
              f"{r.trigger_text()}, {r.solver_text()})" for k, r in enumerate(runs)]
    return "\n".join(lines)


STYLE_NAMES = ["solid", "dashed", "dotted", "dash-dot"]


def style(k):
    return pc.RUN_LINESTYLES[k % len(pc.RUN_LINESTYLES)]


def run_style_handles(runs):
    """Legend entries for the runs' line styles (overlay only)."""
    from matplotlib.lines import Line2D
    if len(runs) < 2:
        return []
    return [Line2D([], [], color="black", linestyle=style(k), label=r.label)
            for k, r in enumerate(runs)]


def uav_handles(run):
    from matplotlib.lines import Line2D
    return [Line2D([], [], color=pc.uav_colour(k), label=f"UAV {i}")
            for k, i in enumerate(run.ids)]


def figure_tracks(plt, runs, number):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch
    xs = np.concatenate([np.concatenate([s[:, 0] for s in r.states] + [r.p_ref[:, 0]])
                         for r in runs])
    ys = np.concatenate([np.concatenate([s[:, 1] for s in r.states] + [r.p_ref[:, 1]])
                         for r in runs])
    for r in runs:
        for centre, _, d_safe in r.zones:
            xs = np.append(xs, [centre[0] - d_safe, centre[0] + d_safe])
            ys = np.append(ys, [centre[1] - d_safe, centre[1] + d_safe])
    span_x, span_y = max(np.ptp(xs), 1.0), max(np.ptp(ys), 1.0)
    height = min(max(11.0 * span_y / span_x + 1.6, 4.0), 9.0)
    fig, ax = plt.subplots(figsize=(13.0, height))
    first = runs[0]
    # Zones: each distinct (centre, R) filled once and each distinct d_safe circle once (the
    # variants of Example 3 differ only in d_safe). Labels go below: the tracks pass above.
    drawn, filled = set(), set()
    for r in runs:
        for centre, radius, d_safe in r.zones:
            key = (tuple(centre), radius, d_safe)
            if key not in drawn:
                drawn.add(key)
                ax.add_patch(Circle(centre, d_safe, fill=False, edgecolor="#8b0000",
                                    linestyle="--", linewidth=1.0, zorder=1))
                ax.annotate(f"$d_\\mathrm{{safe}}$ = {d_safe:g} m",
                            (centre[0], centre[1] - d_safe), textcoords="offset points",
                            xytext=(0, -4), ha="center", va="top", fontsize=8, color="#8b0000")
            if key[:2] not in filled:
                filled.add(key[:2])
                ax.add_patch(Circle(centre, radius, facecolor="#d62728", alpha=0.18,
                                    edgecolor="#8b0000", linewidth=1.0, zorder=1))
                ax.annotate(f"R = {radius:g} m", (centre[0], centre[1]), ha="center",
                            va="center", fontsize=8, color="#8b0000")
    # Formation snapshots of the first run: the topology edges at a few instants.
    T = first.t[-1]
    for ts in np.arange(0.0, T + 1e-9, 20.0):
        c = int(np.argmin(np.abs(first.t - ts)))
        for a, b, _ in first.edges:
            pa, pb = first.position(a)[c], first.position(b)[c]
            ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color="#999999", linewidth=0.8, zorder=2)
        ax.annotate(f"{first.t[c]:g} s", first.centroid[c], textcoords="offset points",
                    xytext=(4, 4), fontsize=7, color="#666666")
    for k, r in enumerate(runs):
        # On top of the tracks: a UAV whose slot is the centroid flies on it.
        ax.plot(r.p_ref[:, 0], r.p_ref[:, 1], color="black", linewidth=1.0,
                linestyle=(0, (6, 4)) if k == 0 else style(k), alpha=0.7, zorder=6)
        ax.plot(r.centroid[:, 0], r.centroid[:, 1], color="#666666", linewidth=1.0,
                linestyle=style(k), zorder=3)
        for n, s in enumerate(r.states):
            ax.plot(s[:, 0], s[:, 1], color=pc.uav_colour(n), linestyle=style(k),
                    linewidth=1.6, zorder=4)
            ax.plot(s[0, 0], s[0, 1], "o", color=pc.uav_colour(n), markersize=5, zorder=5)
            ax.plot(s[-1, 0], s[-1, 1], ">", color=pc.uav_colour(n), markersize=6, zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    handles = uav_handles(first) + [
        Line2D([], [], color="black", linestyle=(0, (6, 4)), alpha=0.7,
               label="reference $p_O^d(t)$"),
        Line2D([], [], color="#666666", label="formation centroid"),
        Line2D([], [], color="#999999", linewidth=0.8, label="formation every 20 s"),
        Line2D([], [], marker="o", color="black", linestyle="", label="start"),
        Line2D([], [], marker=">", color="black", linestyle="", label="end"),
    ]
    if drawn:
        handles += [Patch(facecolor="#d62728", alpha=0.18, edgecolor="#8b0000",
                          label="no-fly zone (radius R)"),
                    Line2D([], [], color="#8b0000", linestyle="--",
                           label=r"safe distance $d_\mathrm{safe}$")]
    handles += run_style_handles(runs)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ax.set_title(title(runs, "Ground tracks", number), loc="left")
    return fig


# Legends beside the axes: the curves fill the plot, from the transient to the steady state.
OUTSIDE = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0}
THRESHOLD_DASHES = [(0, (5, 3)), (0, (2, 2)), (0, (8, 2, 2, 2)), (0, (1, 1))]


def draw_thresholds(ax, runs, key, symbol):
    """The trigger threshold `key` of each run (distinct values once, each naming its runs when
    they differ)."""
    values = {}
    for r in runs:
        value = r.threshold(key)
        if value is not None:
            values.setdefault(value, []).append(r.label)
    for n, (value, labels) in enumerate(sorted(values.items())):
        which = f" ({', '.join(labels)})" if len(values) > 1 or len(labels) < len(runs) else ""
        ax.axhline(value, color="#b22222", linestyle=THRESHOLD_DASHES[n % len(THRESHOLD_DASHES)],
                   linewidth=1.1, label=f"threshold {symbol} = {value:g} m{which}")


def steady_marker(ax, runs):
    for start in sorted({r.steady_after for r in runs if r.has_steady_window()}):
        ax.axvline(start, color="#aaaaaa", linestyle=":", linewidth=1.0,
                   label=f"t = {start:g} s: summary's steady max from here")


def error_axis_scale(ax, series):
    """Log scale when the errors span more than two decades (the opening transient is km, the
    steady formation m): both parts stay readable."""
    values = np.concatenate(series)
    positive = values[values > 0]
    if positive.size and positive.max() / max(np.percentile(positive, 5), 1e-12) > 100:
        ax.set_yscale("log")


def figure_centroid(plt, runs, number):
    fig, ax = plt.subplots(figsize=(12.0, 4.6))
    for k, r in enumerate(runs):
        stats = r.summary_errors()["centroid_error_m"]
        steady_max = stats.get("max_steady", stats.get("max_after_40s"))
        steady = (f"max after {r.steady_after:g} s {steady_max:.1f} m, "
                  if r.has_steady_window() else "")
        label = (f"{r.label if len(runs) > 1 else 'centroid error'} ({steady}"
                 f"final {stats['final']:.1f} m)")
        ax.plot(r.t, r.centroid_error, color="black" if len(runs) == 1 else f"C{k}",
                linestyle=style(k), linewidth=1.5, label=label)
    draw_thresholds(ax, runs, "eps_o", r"$\varepsilon_O$")
    error_axis_scale(ax, [r.centroid_error for r in runs])
    steady_marker(ax, runs)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(r"$\|\frac{1}{N}\sum_i p_i - p_O^d(t)\|$ (m)")
    ax.set_xlim(runs[0].t[0], max(r.t[-1] for r in runs))
    ax.legend(**OUTSIDE)
    ax.set_title(title(runs, "Formation centre error", number), loc="left")
    return fig


def pair_name(a, b):
    return f"{a}–{b}"


def figure_pairwise(plt, runs, number):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(12.0, 7.4), sharex=True)
    first = runs[0]
    pairs = first.edges + first.other_pairs
    for k, r in enumerate(runs):
        for e, (a, b, p_ab) in enumerate(pairs):
            on_edge = e < len(first.edges)
            colour = EDGE_COLOURS[e % len(EDGE_COLOURS)]
            width = 1.5 if on_edge else 1.0
            label = None
            if k == 0:
                label = f"{pair_name(a, b)}" + ("" if on_edge else " (not neighbours)")
            top.plot(r.t, r.edge_distance[e], color=colour, linestyle=style(k), linewidth=width,
                     label=label, alpha=1.0 if on_edge else 0.6)
            if on_edge:
                bottom.plot(r.t, r.edge_error[e], color=colour, linestyle=style(k),
                            linewidth=width, label=label)
    for e, (a, b, p_ab) in enumerate(pairs):
        top.axhline(np.linalg.norm(p_ab), color=EDGE_COLOURS[e % len(EDGE_COLOURS)],
                    linestyle=(0, (1, 3)), linewidth=1.0)
    top.plot([], [], color="#555555", linestyle=(0, (1, 3)), label=r"desired $\|p_{ij}^d\|$")
    top.set_ylabel(r"distance $\|p_i - p_j\|$ (m)")
    top.legend(**OUTSIDE)
    top.set_title(title(runs, "Distances between UAVs", number), loc="left")
    draw_thresholds(bottom, runs, "eps_p", r"$\varepsilon_p$")
    error_axis_scale(bottom, [e for r in runs for e in r.edge_error[:len(r.edges)]])
    steady_marker(bottom, runs)
    bottom.set_ylabel(r"$\|p_i - p_j - p_{ij}^d\|$ (m)")
    bottom.set_xlabel("t (s)")
    bottom.set_xlim(first.t[0], max(r.t[-1] for r in runs))
    handles, labels = bottom.get_legend_handles_labels()
    handles += run_style_handles(runs)
    bottom.legend(handles=handles, **OUTSIDE)
    bottom.set_title("relative-position error per topology edge (i, j)", loc="left", fontsize=10)
    return fig


def figure_events(plt, runs, number):
    from matplotlib.lines import Line2D
    n_rows = len(runs[0].ids) * len(runs)
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(10.0, 3.2 + 0.38 * n_rows + 3.4), sharex=True,
        gridspec_kw={"height_ratios": [0.6 + 0.38 * n_rows, 3.4]})
    counts = {}
    ticks, tick_labels = [], []
    row = 0
    for n, agent_id in enumerate(runs[0].ids):
        for k, r in enumerate(runs):
            y = n_rows - 1 - row
            row += 1
            ticks.append(y)
            tick_labels.append(f"UAV {agent_id}" + (f" · {r.label}" if len(runs) > 1 else ""))
            fired = r.first_fired[n]
            for name in dict.fromkeys(f for f in fired if f):
                times = [r.t[c] for c, f in enumerate(fired) if f == name]
                counts[name] = counts.get(name, 0) + len(times)
                top.plot(times, [y] * len(times), linestyle="", marker="|", markersize=11,
                         markeredgewidth=1.6, color=pc.condition_colour(name))
            top.text(1.005, y, f"{int(r.solved[n].sum())} solves",
                     transform=top.get_yaxis_transform(),
                     va="center", fontsize=8, color=pc.uav_colour(n))
    top.set_yticks(ticks)
    top.set_yticklabels(tick_labels)
    for label, n in zip(top.get_yticklabels(), [k // len(runs) for k in range(n_rows)]):
        label.set_color(pc.uav_colour(n))
    top.set_ylim(-0.7, n_rows - 0.3)
    top.grid(axis="y", visible=False)
    order = list(pc.CONDITION_COLOURS) + sorted(set(counts) - set(pc.CONDITION_COLOURS))
    handles = [Line2D([], [], linestyle="", marker="|", markersize=10, markeredgewidth=2,
                      color=pc.condition_colour(c),
                      label=f"{pc.CONDITION_MEANING.get(c, c)} ({counts[c]})")
               for c in order if c in counts]
    top.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.09, 1.0), borderaxespad=0,
               title="first condition that fired")
    top.set_title(title(runs, "Solve instants (event-triggered instants) and cost", number),
                  loc="left")
    all_positive = all(np.all(c > 0) for r in runs for c in r.cost)
    for k, r in enumerate(runs):
        for n, c in enumerate(r.cost):
            bottom.plot(r.t, c, color=pc.uav_colour(n), linestyle=style(k), linewidth=1.3)
    if all_positive:
        bottom.set_yscale("log")
    bottom.set_ylabel("cost $J_i$ (solved, or the held plan's)")
    bottom.set_xlabel("t (s)")
    # From before t_0, so that the initial solve's mark is not hidden by the frame.
    bottom.set_xlim(runs[0].t[0] - runs[0].delta, max(r.t[-1] for r in runs) + runs[0].delta)
    bottom.legend(handles=uav_handles(runs[0]) + run_style_handles(runs), loc="upper left",
                  bbox_to_anchor=(1.09, 1.0), borderaxespad=0)
    return fig


def figure_controls(plt, runs, number):
    fig, axes = plt.subplots(2, 2, figsize=(12.0, 7.6), sharex=True)
    (ax_a, ax_w), (ax_v, ax_th) = axes
    limits = runs[0].limits
    for k, r in enumerate(runs):
        # Controls are held on [t, t + delta): drawn as steps.
        t_edges = np.append(r.t, r.t[-1] + r.delta)
        for n in range(len(r.ids)):
            colour, ls = pc.uav_colour(n), style(k)
            u = r.controls[n]
            ax_a.stairs(u[:, 0], t_edges, color=colour, linestyle=ls, linewidth=1.2)
            ax_w.stairs(u[:, 1], t_edges, color=colour, linestyle=ls, linewidth=1.2)
            ax_v.plot(r.t, r.states[n][:, 3], color=colour, linestyle=ls, linewidth=1.3)
            ax_th.plot(r.t, r.states[n][:, 2], color=colour, linestyle=ls, linewidth=1.3)
    for ax, key, name in ((ax_a, "a_max", r"$a_\max$"), (ax_w, "omega_max", r"$\omega_\max$")):
        for sign in (1, -1):
            ax.axhline(sign * limits[key], color="#b22222", linestyle="--", linewidth=1.0,
                       label=f"±{name} = {limits[key]:g}" if sign > 0 else None)
        margin = 0.12 * limits[key]
        ax.set_ylim(-limits[key] - margin, limits[key] + margin)
    for value, label, dy in ((limits["v_min"], r"$v_\min$", 3),
                             (limits["v_max"], r"$v_\max$", -11)):
        ax_v.axhline(value, color="#b22222", linestyle="--", linewidth=1.0)
        ax_v.annotate(f"{label} = {value:g}", (runs[0].t[0], value), textcoords="offset points",
                      xytext=(3, dy), fontsize=8, color="#b22222")
    ax_a.set_ylabel("acceleration a (m/s²)")
    ax_w.set_ylabel("angular velocity ω (rad/s)")
    ax_v.set_ylabel("airspeed v (m/s)")
    ax_th.set_ylabel("heading (yaw) θ (rad)")
    ax_a.set_title("control a", loc="left", fontsize=10)
    ax_w.set_title("control ω", loc="left", fontsize=10)
    ax_v.set_title("state v", loc="left", fontsize=10)
    ax_th.set_title("state θ", loc="left", fontsize=10)
    for ax in (ax_v, ax_th):
        ax.set_xlabel("t (s)")
    ax_a.set_xlim(runs[0].t[0], max(r.t[-1] for r in runs) + runs[0].delta)
    handles = uav_handles(runs[0]) + run_style_handles(runs)
    handles += ax_a.get_legend_handles_labels()[0][:1] + ax_w.get_legend_handles_labels()[0][:1]
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(0.87, 0.5), ncol=1)
    fig.suptitle(title(runs, "Controls and states", number), x=0.01, ha="left", fontsize=11)
    fig.tight_layout(rect=(0, 0, 0.86, 1))
    return fig


FIGURES = {"tracks": figure_tracks, "centroid": figure_centroid, "pairwise": figure_pairwise,
           "events": figure_events, "controls": figure_controls}
FILE_KIND = {"tracks": "tracks", "centroid": "centroid_error", "pairwise": "pairwise",
             "events": "events_cost", "controls": "controls_states"}


# --- command line ----------------------------------------------------------------------------


def parse_paper_figures(text):
    """"tracks=11,centroid=12" -> {"tracks": 11, "centroid": 12}."""
    out = {}
    if not text:
        return out
    for item in text.split(","):
        kind, _, value = item.partition("=")
        kind = kind.strip()
        if kind not in KINDS or not value.strip().isdigit():
            raise pc.BadInput(f"--paper-figures: \"{item}\": expected KIND=NUMBER with KIND one "
                              f"of {', '.join(KINDS)}")
        out[kind] = int(value)
    return out


def parse_kinds(text):
    kinds = [k.strip() for k in text.split(",") if k.strip()]
    for k in kinds:
        if k not in KINDS:
            raise pc.BadInput(f"--only: unknown figure \"{k}\" (known: {', '.join(KINDS)})")
    return kinds or KINDS


def record_stem(path):
    base = os.path.basename(path)
    return pc.safe_stem(base[:-5] if base.endswith(".json") else base)


def default_label(run):
    return run.name.split("/", 1)[1] if "/" in run.name else f"{run.name} (default)"


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("records", nargs="+", metavar="RECORD",
                        help="etdmpc.run/2 (or /1) record files (etdmpc run --out, "
                             "results/reproduce/*.json)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for the figures (created if missing)")
    parser.add_argument("--prefix", metavar="NAME",
                        help="file-name prefix (default: the record's file name; only with one "
                             "record or --overlay)")
    parser.add_argument("--format", default="png", choices=["png", "pdf", "svg"],
                        help="image format (default png)")
    parser.add_argument("--overlay", action="store_true",
                        help="draw all records in one set of figures, one line style each "
                             "(solid, dashed, dotted, dash-dot), as the paper compares variants; "
                             "they must fly the same UAVs")
    parser.add_argument("--label", action="append", metavar="TEXT",
                        help="legend label of each record with --overlay, in order (default: "
                             "the variant name)")
    parser.add_argument("--paper-figures", metavar="KIND=N,...",
                        help="cite the paper's figure numbers, e.g. "
                             "tracks=11,centroid=12,pairwise=13,events=14,controls=15: files "
                             "become figN_PREFIX_KIND and titles say \"cf. the paper's Fig. N\"")
    parser.add_argument("--only", default=",".join(KINDS), metavar="KIND,...",
                        help=f"which figures (default all: {','.join(KINDS)})")
    args = parser.parse_args()

    numbers = parse_paper_figures(args.paper_figures)
    kinds = parse_kinds(args.only)
    if args.prefix is not None and len(args.records) > 1 and not args.overlay:
        raise pc.BadInput("--prefix: with several records give --overlay, or plot them one by one")
    if args.label and (not args.overlay or len(args.label) != len(args.records)):
        raise pc.BadInput(f"--label: give one per record ({len(args.records)}) with --overlay")
    runs = []
    for k, path in enumerate(args.records):
        run = Run(path, pc.load_json(path), "")
        run.label = args.label[k] if args.label else default_label(run)
        runs.append(run)
    if args.overlay:
        for r in runs[1:]:
            if r.ids != runs[0].ids or [e[:2] for e in r.edges] != [e[:2] for e in runs[0].edges]:
                raise pc.BadInput(f"{r.path}: --overlay needs the same UAVs and topology as "
                                  f"{runs[0].path}")
        groups = [(args.prefix or "overlay", runs)]
    else:
        groups = [(args.prefix or record_stem(r.path), [r]) for r in runs]

    plt = pc.pyplot()
    pc.make_out_dir(args.out)
    written = []
    for prefix, group in groups:
        for kind in kinds:
            number = numbers.get(kind)
            name = (f"fig{number}_" if number else "") + f"{pc.safe_stem(prefix)}_{FILE_KIND[kind]}"
            pc.save(FIGURES[kind](plt, group, number), args.out, name, args.format, written)
    pc.print_written(written)


if __name__ == "__main__":
    pc.run_main(main)

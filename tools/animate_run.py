#!/usr/bin/python3
"""A video of one closed-loop run: an etdmpc.run/2 record (or the older etdmpc.run/1), written by
`etdmpc run --out` or `etdmpc reproduce`, as an .mp4 (H.264, through Debian's ffmpeg) or an
animated .gif (Pillow), for talks and papers. Headless (matplotlib Agg).

Each frame is, on top, a top-down map of the flight and, under it, a small panel of the formation
errors:

  map     the zones (the disc of radius R filled, the ring at d_safe dashed), the reference path
          p_O^d(t) (grey dashes), each UAV's trail over the last --trail seconds and a triangle
          along its heading (in its colour; between two update instants the state is linearly
          interpolated, as the record holds nothing in between), its planned slot target (a
          ring, with a thin line from the UAV), a dot where a UAV solved, in the colour of the
          condition that decided (the first of steps[k].fired), an orange ring where the escape
          turn acted (steps[k].avoiding), a black x where a solve failed, a grey glyph for a lost
          UAV, and the time
  panel   the centroid error ||(1/N) sum p_i - p_O^d(t)|| and the pairwise error
          max_(i,j) ||p_i - p_j - (s_i - s_j)|| (log scale) with their thresholds
          (scenario.metrics) dashed, the passages shaded, and a cursor at the frame's time

Slot targets: p_O^d(t) + s_i, the slots s_i worked out from desired_offsets as
problems/scenario.cpp does (centred on zero; turned with the path with offsets_frame "path").
That is the planned slot whenever the scenario's passage plan moves no slot: without zones, with
passage_plan disabled (the paper's three examples), or outside its passages
(summary.passages[].entry_s .. exit_s). Inside a passage the plan moves the slots aside, and only
the C++ library works that out: there the slot targets are not drawn and the errors are drawn
thin and dotted, measured against the plain formation and so not the record's summary's, unless
--view-data gives what `etdmpc view RECORD --data FILE` wrote for the same record: then the slot
targets are the planned ones everywhere (linearly between two instants) and the errors are the
ones the record's summary was computed from.

The view follows the formation's centroid at a fixed scale (the largest extent of the formation
over the clip, with margin); --view flight shows the whole clip at once instead.

Frames: N = floor((TO - FROM) * FPS / SPEED) + 1, frame k showing the flight at
t = FROM + k * SPEED / FPS (FROM and TO default to the record's first and last instants), so
a 90 s flight (instants 0 .. 89.5 s) at the defaults (--fps 20 --speed 10) is 180 frames, 9 s of
video. The frame is WIDTH x round(0.75 * WIDTH) pixels (both even, as H.264 wants them).
A .gif holds its frames in memory until the end (about WIDTH x HEIGHT bytes each): for long
clips prefer .mp4.

Not drawn (etdmpc view's page has them): neighbour links, deferred decisions, silent UAVs.

Many UAVs: the same frames are drawn at 1000 UAVs, but above 50 UAVs no ids are written and the
lines from UAVs to their slots are left out (slots are small dots), glyphs are half the size, and
each trail is thinned to every k-th instant so that a frame draws at most about 40 000 trail
segments.

The same record and options give the same frames (nothing random, no wall-clock time in them;
the mp4 is written with ffmpeg's bit-exact flags and no metadata). A progress line goes to
stderr every few seconds of a long render; the written file's path goes to stdout.

Exit code 2 with a one-line error on bad input (a missing file, anything that is not a run record,
malformed JSON, a wrong --out extension, ffmpeg missing for .mp4, nonsense numbers); the video is
rendered into a temporary file beside --out and renamed at the end, so nothing is left then.
"""
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common as pc  # noqa: E402
import plot_run  # noqa: E402

np = pc.numpy_module()

LABEL_LIMIT = 50          # ids and slot lines only up to this many UAVs
TRAIL_SEGMENTS = 40000    # at most about this many trail segments per frame
ASPECT = 0.75             # frame height / width
MAP_SHARE = 0.76          # the map's share of the frame height
PROGRESS_SECONDS = 5.0


# --- options ---------------------------------------------------------------------------------


def positive_number(text, option, fix, low=0.0, high=math.inf, integer=False):
    """float(text) (int with integer) when finite and low < value <= high; BadInput naming
    the option and the fix otherwise."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value) or not (low < value <= high) or \
            (integer and value != int(value)):
        raise pc.BadInput(f"{option} {text}: {fix}")
    return int(value) if integer else value


def time_option(text, option):
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value):
        raise pc.BadInput(f"{option} {text}: expected a time in seconds (a finite number)")
    return value


class Options:
    def __init__(self, args):
        self.out = args.out
        ext = os.path.splitext(args.out)[1].lower()
        if ext not in (".mp4", ".gif"):
            raise pc.BadInput(f"--out {args.out}: the file name must end in .mp4 or .gif (which "
                              "says what to write)")
        self.format = ext[1:]
        if os.path.isdir(args.out):
            raise pc.BadInput(f"--out {args.out}: is a folder; give a file name ending in "
                              f".{self.format}")
        self.fps = positive_number(args.fps, "--fps", "expected frames per second, a number > 0 "
                                   "and <= 120 (default 20)", high=120.0)
        self.speed = positive_number(args.speed, "--speed", "expected seconds of flight per "
                                     "second of video, a number > 0 (default 10)")
        self.width = positive_number(args.width, "--width", "expected an even number of pixels "
                                     "from 160 to 7680 (default 1280)", low=159, high=7680,
                                     integer=True)
        if self.width % 2:
            raise pc.BadInput(f"--width {args.width}: expected an even number of pixels (H.264 "
                              f"needs even sizes); try {self.width + 1}")
        self.height = 2 * round(ASPECT * self.width / 2)
        self.trail = (math.inf if args.trail == "all" else
                      positive_number(args.trail, "--trail", "expected seconds of trail, a "
                                      "number > 0, or all (default 30)"))
        self.t_from = None if args.t_from is None else time_option(args.t_from, "--from")
        self.t_to = None if args.t_to is None else time_option(args.t_to, "--to")
        self.view = args.view
        if self.format == "mp4":
            self.ffmpeg = shutil.which("ffmpeg")
            if self.ffmpeg is None:
                raise pc.BadInput(f"--out {args.out}: writing .mp4 needs ffmpeg, which is not on "
                                  "PATH; install it (apt-get install ffmpeg) or write a .gif")
        else:
            try:
                import PIL.Image  # noqa: F401
            except ImportError as e:
                raise pc.BadInput(f"--out {args.out}: writing .gif needs Pillow, not available to "
                                  f"{sys.executable} ({e}); install python3-pil")

    def clip(self, run):
        t0, t1 = float(run.t[0]), float(run.t[-1])
        a = t0 if self.t_from is None else self.t_from
        b = t1 if self.t_to is None else self.t_to
        if not (t0 - 1e-9 <= a <= t1 + 1e-9):
            raise pc.BadInput(f"--from {self.t_from}: outside the flight ({t0:g} to {t1:g} s)")
        if not (t0 - 1e-9 <= b <= t1 + 1e-9):
            raise pc.BadInput(f"--to {self.t_to}: outside the flight ({t0:g} to {t1:g} s)")
        if b <= a:
            raise pc.BadInput(f"--to {b:g}: must be later than --from {a:g}")
        return a, b


def frame_times(t_from, t_to, fps, speed):
    """The frames' flight times: N = floor((t_to - t_from) * fps / speed) + 1."""
    n = int(math.floor((t_to - t_from) * fps / speed + 1e-9)) + 1
    return t_from + np.arange(n) * (speed / fps)


# --- the record --------------------------------------------------------------------------------


def read_record(path):
    """plot_run.Run of `path`, with what the video draws besides; BadInput naming the file."""
    if os.path.isdir(path):
        raise pc.BadInput(f"{path}: is a folder; give a run record (etdmpc run --out FILE)")
    try:
        record = pc.load_json(path)
    except pc.BadInput:
        # A JSON Lines file (a suite's cells) reads as malformed JSON: say what it is instead.
        schema = first_line_schema(path)
        if schema is not None:
            raise pc.BadInput(f"{path}: a JSON Lines file of {schema}, not a run record; give "
                              "an etdmpc.run/2 record (etdmpc run --out, results/reproduce/*.json)")
        raise
    if not isinstance(record, dict) or record.get("schema") not in plot_run.SCHEMAS:
        schema = record.get("schema") if isinstance(record, dict) else None
        raise pc.BadInput(f"{path}: not an etdmpc.run/2 (or /1) record (schema: "
                          f"{schema if schema is not None else 'none'}); give a run record "
                          "(etdmpc run --out, results/reproduce/*.json)")
    run = plot_run.Run(path, record, "")
    read_extras(run, record, path)
    return run


def read_view_data(run, path):
    """The planned slots and the summary's errors from `etdmpc view RECORD --data FILE`, which
    must be of this record (the same instants and UAVs); BadInput naming --view-data."""
    where = f"--view-data {path}"
    data = pc.load_json(path)
    if not isinstance(data, dict) or data.get("schema") != "etdmpc.view/1":
        raise pc.BadInput(f"{where}: not etdmpc.view/1 data; write it with etdmpc view "
                          f"{run.path} --data {path}")
    times, ids = data.get("times"), data.get("ids")
    if (not isinstance(times, list) or len(times) != len(run.t) or ids != list(run.ids)
            or not np.allclose(np.asarray(times, float), run.t, rtol=0.0, atol=1e-9)):
        raise pc.BadInput(f"{where}: is not of {run.path} (other instants or UAVs); write it "
                          f"with etdmpc view {run.path} --data {path}")
    try:
        slots = np.stack([np.asarray(data["slot_x"], float), np.asarray(data["slot_y"], float)],
                         axis=-1)                                        # agent, instant, xy
        series = data["series"]
        errors = (np.asarray(series["centroid"], float), np.asarray(series["pairwise"], float))
    except (KeyError, TypeError, ValueError) as e:
        raise pc.BadInput(f"{where}: slot_x, slot_y or series unreadable ({e}); write it again "
                          f"with etdmpc view {run.path} --data {path}")
    if slots.shape != (len(run.ids), len(run.t), 2) or any(e.shape != run.t.shape for e in errors):
        raise pc.BadInput(f"{where}: slot_x, slot_y or series do not hold one value per UAV and "
                          f"instant; write it again with etdmpc view {run.path} --data {path}")
    run.planned_slots = np.transpose(slots, (1, 0, 2))                  # instant, agent, xy
    run.view_errors = errors


def first_line_schema(path):
    import json
    try:
        with open(path, encoding="utf-8") as f:
            line = json.loads(f.readline())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return line.get("schema") if isinstance(line, dict) and isinstance(line.get("schema"),
                                                                         str) else None


def read_extras(run, record, where):
    scenario = record["scenario"]
    metrics = scenario.get("metrics") if isinstance(scenario.get("metrics"), dict) else {}
    run.centroid_threshold = float(metrics.get("centroid_threshold_m", 30.0))
    run.pairwise_threshold = float(metrics.get("pairwise_threshold_m", 30.0))
    run.offsets_turn = scenario.get("offsets_frame") == "path"
    n, m = len(run.ids), len(run.t)
    run.avoiding = np.zeros((n, m), bool)
    run.failed = np.zeros((n, m), bool)
    run.lost = np.zeros((n, m), bool)
    for i, agent in enumerate(record["agents"]):
        for k, s in enumerate(agent["steps"]):
            run.avoiding[i, k] = s.get("avoiding") is True
            run.lost[i, k] = s.get("fault") == "lost"
            solver = s.get("solver")
            run.failed[i, k] = (bool(s["solved"]) and isinstance(solver, dict)
                                and solver.get("status") in ("infeasible", "failed"))
    summary = record.get("summary") if isinstance(record.get("summary"), dict) else {}
    run.passages = []
    for k, p in enumerate(summary.get("passages") or []):
        w = f"{where}.summary.passages[{k}]"
        run.passages.append((pc.number(p, "entry_s", w), pc.number(p, "exit_s", w)))
    run.slots = solve_slots(run, scenario, where + ".scenario")
    run.planned_slots = None  # [instant, agent, xy] from --view-data
    run.view_errors = None
    run.positions = np.stack([s[:, :2] for s in run.states])         # agent, instant, xy
    run.solved_matrix = np.stack(run.solved)
    run.headings = np.unwrap(np.stack([s[:, 2] for s in run.states]), axis=1)


def solve_slots(run, scenario, where):
    """s_i with p_ij^d = s_i - s_j over every given offset, centred on zero
    (problems/scenario.cpp, solve_slots)."""
    order = {agent_id: k for k, agent_id in enumerate(run.ids)}
    links = {k: [] for k in range(len(run.ids))}
    for a, b, p_ab in run.edges + run.other_pairs:  # p_ab = s_a - s_b
        links[order[a]].append((order[b], p_ab))
        links[order[b]].append((order[a], -p_ab))
    slots = np.full((len(run.ids), 2), np.nan)
    for root in range(len(run.ids)):
        if not np.isnan(slots[root, 0]):
            continue
        slots[root] = 0.0
        queue = [root]
        while queue:
            u = queue.pop(0)
            for v, p_uv in links[u]:
                if np.isnan(slots[v, 0]):
                    slots[v] = slots[u] - p_uv
                    queue.append(v)
    return slots - slots.mean(axis=0)


def reference_heading(run, t):
    """The reference's heading at the times t (polyline: the segment's), for the path frame."""
    r = run.reference
    if r["type"] == "line":
        v = np.array(r["velocity"], float)
        return np.full(len(t), math.atan2(v[1], v[0]))
    wp = r["waypoints"]
    times = np.array([w["t"] for w in wp], float)
    points = np.array([w["p"] for w in wp], float)
    if len(times) == 1:
        return np.zeros(len(t))
    seg = np.searchsorted(times[1:-1], t, side="right")
    d = points[seg + 1] - points[seg]
    return np.arctan2(d[:, 1], d[:, 0])


def slot_targets(run, t):
    """p_O^d(t) + s_i (turned with the path in its frame): [instant, agent, xy]; with
    --view-data the planned slots, linearly between two instants."""
    t = np.atleast_1d(np.asarray(t, float))
    if run.planned_slots is not None:
        k = np.clip(np.searchsorted(run.t, t, side="right") - 1, 0, len(run.t) - 1)
        k1 = np.minimum(k + 1, len(run.t) - 1)
        span = np.where(k1 > k, run.t[k1] - run.t[k], 1.0)
        w = np.clip(np.where(k1 > k, (t - run.t[k]) / span, 0.0), 0.0, 1.0)[:, None, None]
        return run.planned_slots[k] + w * (run.planned_slots[k1] - run.planned_slots[k])
    ref = run.reference_position(t)
    s = np.broadcast_to(run.slots, (len(t),) + run.slots.shape)
    if run.offsets_turn:
        angle = reference_heading(run, t) - reference_heading(run, np.array([run.t[0]]))[0]
        c, si = np.cos(angle)[:, None], np.sin(angle)[:, None]
        s = np.stack([c * s[:, :, 0] - si * s[:, :, 1], si * s[:, :, 0] + c * s[:, :, 1]], -1)
    return ref[:, None, :] + s


def in_passage(run, t):
    """Where the plain slots are not the planned ones (never, with --view-data)."""
    t = np.atleast_1d(t)
    out = np.zeros(len(t), bool)
    if run.planned_slots is not None:
        return out
    for a, b in run.passages:
        out |= (t >= a - 1e-9) & (t <= b + 1e-9)
    return out


def formation_errors(run):
    """Centroid and pairwise error at the record's instants against the plain formation, over
    the UAVs not lost (mpc::formation_errors without the passage plan); with --view-data the
    summary's own, against the planned formation."""
    if run.view_errors is not None:
        return run.view_errors
    targets = slot_targets(run, run.t)                                 # instant, agent, xy
    alive = ~run.lost                                                  # agent, instant
    count = alive.sum(axis=0)
    p = np.where(alive[:, :, None], run.positions, 0.0).sum(axis=0)
    mean = p / np.maximum(count, 1)[:, None]
    centroid = np.where(count > 0, np.linalg.norm(mean - run.reference_position(run.t), axis=1),
                        0.0)
    order = {agent_id: k for k, agent_id in enumerate(run.ids)}
    pairwise = np.zeros(len(run.t))
    if run.edges:
        a = np.array([order[e[0]] for e in run.edges])
        b = np.array([order[e[1]] for e in run.edges])
        rel = run.positions[a] - run.positions[b]                      # edge, instant, xy
        want = np.transpose(targets[:, a] - targets[:, b], (1, 0, 2))  # edge, instant, xy
        error = np.linalg.norm(rel - want, axis=2)
        error[~(alive[a] & alive[b])] = 0.0
        pairwise = error.max(axis=0)
    return centroid, pairwise


# --- drawing -----------------------------------------------------------------------------------


def interpolate(run, t):
    """Positions [agent, xy] and headings [agent] at t, linearly between two instants."""
    k = int(np.clip(np.searchsorted(run.t, t, side="right") - 1, 0, len(run.t) - 1))
    if k == len(run.t) - 1:
        return run.positions[:, k], run.headings[:, k], k
    u = (t - run.t[k]) / (run.t[k + 1] - run.t[k])
    p = run.positions[:, k] + u * (run.positions[:, k + 1] - run.positions[:, k])
    h = run.headings[:, k] + u * (run.headings[:, k + 1] - run.headings[:, k])
    return p, h, k


def triangles(p, h, size):
    """A triangle along each heading: [agent, 3 vertices, xy]."""
    local = np.array([[1.0, 0.0], [-0.6, 0.5], [-0.6, -0.5]]) * size
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    x = c * local[None, :, 0] - s * local[None, :, 1]
    y = s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x + p[:, None, 0], y + p[:, None, 1]], -1)


class Animation:
    def __init__(self, plt, run, options, t_from, t_to):
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.patches import Circle
        self.run, self.o = run, options
        self.t_from, self.t_to = t_from, t_to
        n = len(run.ids)
        self.many = n > LABEL_LIMIT
        self.colours = [pc.uav_colour(k) for k in range(n)]
        self.fig = plt.figure(figsize=(options.width / 100, options.height / 100), dpi=100)
        scale = options.width / 1280
        fs = max(5.0, 9.0 * scale)
        top = self.fig.add_axes([0.06, 1 - MAP_SHARE, 0.92, MAP_SHARE - 0.06])
        bottom = self.fig.add_axes([0.06, 0.06, 0.92, 1 - MAP_SHARE - 0.13])
        self.ax, self.panel = top, bottom
        top.set_aspect("equal", adjustable="datalim")
        top.tick_params(labelsize=fs * 0.85)
        bottom.tick_params(labelsize=fs * 0.85)
        top.set_title(run.description(), loc="left", fontsize=fs)
        clip = (run.t >= t_from - 1e-9) & (run.t <= t_to + 1e-9)
        self.clip = clip
        # Zones and the reference.
        for centre, radius, d_safe in run.zones:
            top.add_patch(Circle(centre, radius, facecolor="#d62728", alpha=0.18,
                                 edgecolor="#8b0000", linewidth=1.0, zorder=1))
            top.add_patch(Circle(centre, d_safe, fill=False, edgecolor="#8b0000",
                                 linestyle="--", linewidth=1.0, zorder=1))
        t_ref = np.linspace(run.t[0], run.t[-1], max(2, 4 * len(run.t)))
        ref = run.reference_position(t_ref)
        top.plot(ref[:, 0], ref[:, 1], color="#777777", linestyle=(0, (6, 4)), linewidth=1.0,
                 zorder=2)
        # The view: a fixed scale about the centroid, or the whole clip.
        p_clip = run.positions[:, clip]
        if options.view == "flight":
            xs = [p_clip[..., 0].ravel(), ref[:, 0]]
            ys = [p_clip[..., 1].ravel(), ref[:, 1]]
            self.view_half = None
            self.flight_box = (np.min(np.concatenate(xs)), np.max(np.concatenate(xs)),
                               np.min(np.concatenate(ys)), np.max(np.concatenate(ys)))
        else:
            centred = p_clip - p_clip.mean(axis=0, keepdims=True)
            extent = float(np.max(np.abs(centred))) if centred.size else 0.0
            spread = float(np.max(np.abs(run.slots))) if len(run.slots) else 0.0
            self.view_half = 1.25 * max(extent, spread, 300.0) + 200.0
        self.glyph_size = max(40.0, (self.view_half or 2000.0) / 28.0)
        if self.many:
            self.glyph_size /= 2.0
        # Dynamic artists.
        self.trails = LineCollection([], linewidths=0.8 if self.many else 1.2, zorder=3)
        top.add_collection(self.trails)
        self.slot_lines = LineCollection([], colors="#999999", linewidths=0.6, zorder=3)
        top.add_collection(self.slot_lines)
        self.slot_rings = top.scatter([], [], s=(8 if self.many else 36) * scale ** 2,
                                      facecolors="none", linewidths=0.9, zorder=4)
        self.solves = top.scatter([], [], s=(4 if self.many else 12) * scale ** 2,
                                  linewidths=0, zorder=5)
        self.escapes = top.scatter([], [], s=40 * scale ** 2, facecolors="none",
                                   edgecolors="#ff7f0e", linewidths=1.0, zorder=5)
        self.fails = top.scatter([], [], s=30 * scale ** 2, marker="x", c="black",
                                 linewidths=1.0, zorder=6)
        self.glyphs = PolyCollection([], closed=True, linewidths=0.4, edgecolors="black",
                                     zorder=7)
        top.add_collection(self.glyphs)
        self.labels = [] if self.many else [
            top.text(0, 0, str(i), fontsize=fs * 0.8, zorder=8, clip_on=True)
            for i in run.ids]
        self.clock = top.text(0.01, 0.97, "", transform=top.transAxes, fontsize=fs * 1.2,
                              va="top", ha="left", zorder=9,
                              bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"))
        # Solve, escape and failure events: flat arrays, selected by time per frame.
        sel = np.nonzero(run.solved_matrix)
        self.solve_t = run.t[sel[1]]
        self.solve_xy = run.positions[sel[0], sel[1]]
        self.solve_c = [pc.condition_colour(run.first_fired[i][k]) for i, k in zip(*sel)]
        esc = np.nonzero(run.avoiding)
        self.esc_t, self.esc_xy = run.t[esc[1]], run.positions[esc[0], esc[1]]
        fail = np.nonzero(run.failed)
        self.fail_t, self.fail_xy = run.t[fail[1]], run.positions[fail[0], fail[1]]
        self.trail_stride = max(1, math.ceil(n * min(len(run.t), self.trail_instants())
                                             / TRAIL_SEGMENTS))
        self.draw_panel(fs)

    def trail_instants(self):
        if not math.isfinite(self.o.trail):
            return len(self.run.t)
        delta = self.run.delta if self.run.delta > 0 else 1.0
        return int(self.o.trail / delta) + 2

    def draw_panel(self, fs):
        run, ax = self.run, self.panel
        centroid, pairwise = formation_errors(run)
        floor = 1e-2
        exact = ~in_passage(run, run.t)
        for values, colour, name in ((centroid, "#1f77b4", "centroid"),
                                     (pairwise, "#d62728", "pairwise")):
            v = np.maximum(values, floor)
            ax.plot(run.t, np.where(exact, v, np.nan), color=colour, linewidth=1.2,
                    label=f"{name} error")
            if not exact.all():
                ax.plot(run.t, v, color=colour, linewidth=0.7, linestyle=":")
        ax.axhline(run.centroid_threshold, color="#1f77b4", linestyle="--", linewidth=0.8)
        ax.axhline(run.pairwise_threshold, color="#d62728", linestyle=(0, (2, 3)), linewidth=0.8,
                   label=f"thresholds {run.centroid_threshold:g} / {run.pairwise_threshold:g} m")
        for a, b in run.passages:
            ax.axvspan(a, b, color="#fff2a8", alpha=0.8, zorder=0,
                       label=("passage" if run.planned_slots is not None else
                              "passage (dotted: vs the plain formation)") if (a, b) ==
                       run.passages[0] else None)
        ax.set_yscale("log")
        ax.set_xlim(self.t_from, self.t_to)
        ax.set_xlabel("t (s)", fontsize=fs * 0.9, labelpad=1)
        ax.set_ylabel("error (m)", fontsize=fs * 0.9)
        # Above the panel, in the gap under the map: the curves fill the panel.
        ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=fs * 0.75, ncol=4,
                  borderaxespad=0.2, frameon=False)
        self.cursor = ax.axvline(self.t_from, color="black", linewidth=1.0)

    def frame(self, t):
        run, o = self.run, self.o
        p, h, k = interpolate(run, t)
        lost = run.lost[:, k]
        # Trails: instants in (t - trail, t], thinned, ending at the interpolated position.
        window = (run.t > t - o.trail - 1e-9) & (run.t <= t + 1e-9)
        idx = np.nonzero(window)[0][::-1][::self.trail_stride][::-1]
        pts = np.concatenate([run.positions[:, idx], p[:, None, :]], axis=1)
        if pts.shape[1] >= 2:
            segs = np.stack([pts[:, :-1], pts[:, 1:]], axis=2).reshape(-1, 2, 2)
            cols = np.repeat(np.arange(len(run.ids)), pts.shape[1] - 1)
            self.trails.set_segments(segs)
            self.trails.set_color([self.colours[c] for c in cols])
        else:
            self.trails.set_segments([])
        # Slot targets (not inside a passage: the plan moves them there).
        if in_passage(run, t)[0]:
            self.slot_rings.set_offsets(np.empty((0, 2)))
            self.slot_lines.set_segments([])
        else:
            slots = slot_targets(run, t)[0]
            self.slot_rings.set_offsets(slots)
            self.slot_rings.set_edgecolors(self.colours)
            self.slot_lines.set_segments([] if self.many else
                                         list(np.stack([p, slots], axis=1)))
        # Markers along the trail's window.
        self.set_points(self.solves, self.solve_t, self.solve_xy, t, self.solve_c)
        self.set_points(self.escapes, self.esc_t, self.esc_xy, t)
        self.set_points(self.fails, self.fail_t, self.fail_xy, t)
        self.glyphs.set_verts(list(triangles(p, h, self.glyph_size)))
        self.glyphs.set_facecolors(["#aaaaaa" if lost[i] else self.colours[i]
                                    for i in range(len(run.ids))])
        for i, label in enumerate(self.labels):
            label.set_position((p[i, 0] + self.glyph_size, p[i, 1] + self.glyph_size))
        self.clock.set_text(f"t = {t:.1f} s")
        self.cursor.set_xdata([t, t])
        self.set_view(p[~lost] if (~lost).any() else p)

    def set_points(self, artist, times, xy, t, colours=None):
        mask = (times > t - self.o.trail - 1e-9) & (times <= t + 1e-9)
        artist.set_offsets(xy[mask] if mask.any() else np.empty((0, 2)))
        if colours is not None and mask.any():
            artist.set_facecolors([c for c, m in zip(colours, mask) if m])

    def set_view(self, p):
        if self.view_half is None:
            x0, x1, y0, y1 = self.flight_box
            margin = 0.05 * max(x1 - x0, y1 - y0, 1000.0)
            self.ax.set_xlim(x0 - margin, x1 + margin)
            self.ax.set_ylim(y0 - margin, y1 + margin)
            return
        c = p.mean(axis=0)
        box = self.ax.get_position()
        ratio = (box.height * self.o.height) / (box.width * self.o.width)
        half_x = self.view_half / min(1.0, ratio)
        half_y = half_x * ratio
        self.ax.set_xlim(c[0] - half_x, c[0] + half_x)
        self.ax.set_ylim(c[1] - half_y, c[1] + half_y)

    def rgba(self):
        self.fig.canvas.draw()
        buffer = np.asarray(self.fig.canvas.buffer_rgba())
        if buffer.shape[:2] != (self.o.height, self.o.width):
            raise RuntimeError(f"frame of {buffer.shape[1]}x{buffer.shape[0]}, expected "
                               f"{self.o.width}x{self.o.height}")
        return buffer


# --- writing -----------------------------------------------------------------------------------


class Mp4Writer:
    def __init__(self, options, path):
        command = [options.ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-f", "rawvideo",
                   "-pix_fmt", "rgba", "-s", f"{options.width}x{options.height}",
                   "-r", f"{options.fps:g}", "-i", "-", "-c:v", "libx264", "-pix_fmt",
                   "yuv420p", "-crf", "20", "-fflags", "+bitexact", "-flags:v", "+bitexact",
                   "-map_metadata", "-1", "-f", "mp4", path]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def add(self, rgba):
        self.process.stdin.write(np.ascontiguousarray(rgba).tobytes())

    def finish(self):
        self.process.stdin.close()
        error = self.process.stderr.read().decode(errors="replace").strip()
        if self.process.wait() != 0:
            raise pc.BadInput(f"ffmpeg failed: {error.splitlines()[-1] if error else 'no message'}")

    def abort(self):
        self.process.kill()
        self.process.wait()


class GifWriter:
    def __init__(self, options, path):
        self.path, self.frames = path, []
        self.duration = round(1000.0 / options.fps)

    def add(self, rgba):
        import PIL.Image
        image = PIL.Image.fromarray(np.ascontiguousarray(rgba[:, :, :3]), "RGB")
        self.frames.append(image.quantize(colors=128, method=PIL.Image.Quantize.MEDIANCUT,
                                          dither=PIL.Image.Dither.NONE))

    def finish(self):
        first, rest = self.frames[0], self.frames[1:]
        first.save(self.path, format="GIF", save_all=True, append_images=rest,
                   duration=self.duration, loop=0, optimize=False)

    def abort(self):
        self.frames = []


def render(plt, run, options, t_from, t_to):
    times = frame_times(t_from, t_to, options.fps, options.speed)
    folder = os.path.dirname(os.path.abspath(options.out))
    if not os.path.isdir(folder):
        raise pc.BadInput(f"--out {options.out}: no folder {folder}; create it first")
    base = os.path.basename(options.out)
    temporary = os.path.join(folder, f".{base}.partial-{os.getpid()}.{options.format}")
    animation = Animation(plt, run, options, t_from, t_to)
    writer = None
    try:
        writer = (Mp4Writer if options.format == "mp4" else GifWriter)(options, temporary)
        start = last = time.monotonic()
        for k, t in enumerate(times):
            animation.frame(float(t))
            writer.add(animation.rgba())
            now = time.monotonic()
            if now - last >= PROGRESS_SECONDS:
                last = now
                print(f"animate_run.py: frame {k + 1}/{len(times)} (t = {t:.1f} s), "
                      f"{now - start:.0f} s", file=sys.stderr, flush=True)
        writer.finish()
        os.replace(temporary, options.out)
    except BaseException:
        if writer is not None:
            writer.abort()
        if os.path.exists(temporary):
            os.remove(temporary)
        raise
    finally:
        plt.close(animation.fig)
    return len(times)


def main():
    parser = pc.ArgumentParser(__doc__)
    parser.add_argument("record", metavar="RECORD",
                        help="etdmpc.run/2 (or /1) record (etdmpc run --out, "
                             "results/reproduce/*.json)")
    parser.add_argument("--out", required=True, metavar="FILE",
                        help="the video: FILE.mp4 (H.264, needs ffmpeg) or FILE.gif (Pillow); "
                             "the folder must exist")
    parser.add_argument("--fps", default="20", metavar="N", help="frames per second (default 20)")
    parser.add_argument("--speed", default="10", metavar="X",
                        help="seconds of flight per second of video (default 10)")
    parser.add_argument("--width", default="1280", metavar="PX",
                        help="frame width in pixels, even (default 1280; height 0.75 x width)")
    parser.add_argument("--trail", default="30", metavar="S",
                        help="seconds of trail behind each UAV, and of markers, or 'all' "
                             "(default 30)")
    parser.add_argument("--from", dest="t_from", metavar="S",
                        help="first frame's time, s (default the record's first instant)")
    parser.add_argument("--to", dest="t_to", metavar="S",
                        help="last time a frame may show, s (default the record's last instant)")
    parser.add_argument("--view", default="follow", choices=["follow", "flight"],
                        help="follow: the formation at a fixed scale (default); flight: the "
                             "whole clip at once")
    parser.add_argument("--view-data", metavar="FILE",
                        help="what `etdmpc view RECORD --data FILE` wrote for this record: the "
                             "planned slots (passages included) and the summary's errors")
    args = parser.parse_args()
    options = Options(args)
    run = read_record(args.record)
    if args.view_data is not None:
        read_view_data(run, args.view_data)
    t_from, t_to = options.clip(run)
    plt = pc.pyplot()
    started = time.monotonic()
    frames = render(plt, run, options, t_from, t_to)
    print(f"animate_run.py: {frames} frames, {options.width}x{options.height}, "
          f"{time.monotonic() - started:.1f} s", file=sys.stderr)
    print(options.out)


if __name__ == "__main__":
    pc.run_main(main)

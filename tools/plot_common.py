"""Shared helpers of the plot_*.py tools: one-line errors with exit code 2, JSON input, the
matplotlib (Agg) set-up, consistent colours and saving figures.

Every tool checks its whole input before it creates the output folder or writes a figure, so a
bad input leaves nothing behind.
"""
import argparse
import json
import math
import os
import sys

EXIT_BAD_INPUT = 2

# UAV colours: the paper draws UAVs 1, 2, 3 in red, green and blue (Section IV, Fig. 11); further
# UAVs continue with distinct colours.
UAV_COLOURS = ["#d62728", "#2ca02c", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
               "#17becf", "#bcbd22", "#7f7f7f"]

# Trigger conditions (docs/triggers.md): one colour each, the same in every figure.
CONDITION_COLOURS = {
    "initial": "#000000",
    "always": "#7f7f7f",
    "E1": "#d62728",  # zone
    "E2": "#ff7f0e",  # saturation
    "E3": "#2ca02c",  # relative position
    "E4": "#1f77b4",  # formation centre
    "E5": "#9467bd",  # cost increase
    "E6": "#8c564b",  # horizon used up
}
CONDITION_MEANING = {
    "initial": "initial solve (t = 0)",
    "always": "time-triggered",
    "E1": "E1 no-fly zone",
    "E2": "E2 saturation",
    "E3": "E3 relative position",
    "E4": "E4 formation centre",
    "E5": "E5 cost increase",
    "E6": "E6 horizon used up",
}

# Line styles for several runs in one figure: the paper's solid / dashed / dotted (Fig. 11).
RUN_LINESTYLES = ["-", "--", ":", "-."]


class BadInput(Exception):
    """An input problem, reported as one line and exit code 2."""


def add_figure_arguments(parser, prefix_default):
    """--out DIR, --prefix NAME and --format, as every figure tool takes them."""
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="folder for the figures (created if missing)")
    parser.add_argument("--prefix", metavar="NAME",
                        help=f"file-name prefix (default: {prefix_default})")
    parser.add_argument("--format", default="png", choices=["png", "pdf", "svg"],
                        help="image format (default png)")


def fail(message):
    """Print one line to stderr and exit with code 2."""
    text = " ".join(str(message).split())  # one line, whatever the message held
    print("error: " + text, file=sys.stderr)
    sys.exit(EXIT_BAD_INPUT)


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the tools' convention: a usage error is one line and exit code 2."""

    def __init__(self, doc):
        super().__init__(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)

    def error(self, message):
        fail(f"{self.prog}: {message} (see --help)")


def run_main(main):
    """Run `main()`, turning BadInput (and a missing matplotlib) into one line and exit code 2."""
    try:
        main()
    except BadInput as e:
        fail(e)


def load_json(path):
    """The JSON document in `path`; BadInput when unreadable or malformed."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise BadInput(f"{path}: cannot read ({e.strerror})")
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: malformed JSON ({e})")


def json_lines(path):
    """(where, object) for each non-blank line of the JSON Lines file `path`, `where` being
    "path:line"; BadInput when unreadable or a line is malformed."""
    out = []
    try:
        with open(path, encoding="utf-8") as f:
            for n, text in enumerate(f, 1):
                if not text.strip():
                    continue
                try:
                    out.append((f"{path}:{n}", json.loads(text)))
                except json.JSONDecodeError as e:
                    raise BadInput(f"{path}:{n}: not a JSON line ({e})")
    except OSError as e:
        raise BadInput(f"{path}: cannot read ({e.strerror})")
    return out


SUITE_CELLS_SCHEMA = "etdmpc.suite/1"


def suite_cells(path, read_cell):
    """[read_cell(line, where)] for each line of an `etdmpc suite` cells file; BadInput on a line
    that is not a suite cells line, and on a file without any."""
    cells = []
    for where, line in json_lines(path):
        if not isinstance(line, dict) or line.get("schema") != SUITE_CELLS_SCHEMA:
            raise BadInput(f"{where}: not an {SUITE_CELLS_SCHEMA} cells line")
        cells.append(read_cell(line, where))
    if not cells:
        raise BadInput(f"{path}: no cells (was nothing flown yet?)")
    return cells


def field(obj, key, where, kind=None):
    """obj[key], checked: BadInput naming `where.key` when missing or of the wrong kind.
    `kind` is a type or tuple of types (numbers: use number())."""
    if not isinstance(obj, dict):
        raise BadInput(f"{where}: expected an object")
    if key not in obj:
        raise BadInput(f"{where}.{key}: missing field")
    value = obj[key]
    if kind is not None and not isinstance(value, kind):
        raise BadInput(f"{where}.{key}: expected {kind_name(kind)}, got {type(value).__name__}")
    return value


def number(obj, key, where, allow_null=False):
    """A finite number obj[key] (or None when allow_null and it is null)."""
    value = field(obj, key, where)
    if value is None and allow_null:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BadInput(f"{where}.{key}: expected a finite number, got {json.dumps(value)[:40]}")
    return float(value)


def kind_name(kind):
    names = {dict: "an object", list: "an array", str: "a string", int: "an integer",
             float: "a number", bool: "a boolean"}
    if isinstance(kind, tuple):
        return " or ".join(names.get(k, k.__name__) for k in kind)
    return names.get(kind, kind.__name__)


def numpy_module():
    """numpy, or a one-line error and exit code 2 when it is missing."""
    try:
        import numpy
    except ImportError as e:
        fail(f"numpy is not available to {sys.executable} ({e}); install python3-numpy")
    return numpy


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display); BadInput when matplotlib is missing."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise BadInput(f"matplotlib is not available to {sys.executable} ({e}); "
                       "install python3-matplotlib")
    plt.rcParams.update({
        "figure.dpi": 110,
        "savefig.dpi": 110,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.titlesize": 11,
        "axes.labelsize": 10,
        "legend.fontsize": 8,
        "legend.framealpha": 0.85,
    })
    return plt


def make_out_dir(path):
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise BadInput(f"--out {path}: cannot create the folder ({e.strerror})")


def save(fig, out_dir, name, fmt, written):
    """Save `fig` as out_dir/name.fmt (through a temporary name, so no half-written file is left),
    close it and record the path in `written`."""
    import matplotlib.pyplot as plt
    path = os.path.join(out_dir, f"{name}.{fmt}")
    temporary = os.path.join(out_dir, f".{name}.tmp.{fmt}")
    fig.savefig(temporary, format=fmt, bbox_inches="tight")
    plt.close(fig)
    os.replace(temporary, path)
    written.append(path)
    return path


def print_written(written):
    for path in written:
        print(path)


def uav_colour(index):
    return UAV_COLOURS[index % len(UAV_COLOURS)]


def condition_colour(name):
    return CONDITION_COLOURS.get(name, "#bcbd22")


def safe_stem(text):
    """A file-name-safe version of `text` (letters, digits, '-', '_', '.')."""
    out = "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in text)
    return out.strip("-") or "plot"

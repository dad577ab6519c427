#!/usr/bin/python3
"""A standalone reference evaluator of local FHOCP files (schema "etdmpc.fhocp/1").

Written from the formulas of docs/fhocp-format.md with plain NumPy, sharing no code with etdmpc,
so that the program's cost can be checked by an independent implementation (and so that anyone
can see what the numbers in a library file mean).

Usage:
    fhocp_reference.py FILE [--x start|recorded|best_known|JSON|@FILE]

prints the cost (repr, 17 significant digits) and its terms, one per line; the constraint values
with --constraints. As a module: evaluate(document, x) -> dict with "cost", the terms and
"airspeed"/"clearance", the constraint values c(x) <= 0.

Zone detours ("zone_detour": "lateral") move the tracking targets round the zones by a rule of
their own (problems/zone_detour.hpp); the reference does not implement them and says so.
"""

import argparse
import json
import math
import sys

import numpy as np

SCHEMA = "etdmpc.fhocp/1"


class BadInput(Exception):
    """A bad file or point: the message is '<field>: <reason>'."""


def _moment_integrals(phi):
    """I0 = integral_0^1 exp(i phi u) du and I1 = integral_0^1 u exp(i phi u) du, elementwise.

    Written about the midpoint u = 1/2 (u = 1/2 + s): with x = phi / 2,
      I0 = exp(i x) sin(x) / x,
      I1 = exp(i x) (sin(x) / (2 x) + i j1(x) / 2),   j1(x) = (sin x - x cos x) / x^2,
    j1 the spherical Bessel function, by its power series where the closed form would cancel.
    """
    x = np.asarray(phi, dtype=float) / 2.0
    sinc = np.sinc(x / np.pi)  # sin(x)/x, exact at 0
    small = np.abs(x) < 0.25
    # j1(x) = sum_k (-1)^k (2k+2) x^(2k+1) / (2k+3)!
    series = np.zeros_like(x)
    for k in range(10, -1, -1):
        series = series * x * x + (-1) ** k * (2 * k + 2) / math.factorial(2 * k + 3)
    series = series * x
    with np.errstate(invalid="ignore", divide="ignore"):
        closed = (np.sin(x) - x * np.cos(x)) / (x * x)
    j1 = np.where(small, series, closed)
    turn = np.exp(1j * x)
    return turn * sinc, turn * (0.5 * sinc + 0.5j * j1)


def states(problem, x):
    """Node states 0..K*substeps under the controls x: (positions [n, 2], heading [n], speed [n]).

    The unicycle (1): p' = v (cos theta, sin theta), theta' = omega, v' = a, with (a, omega)
    constant over each interval of length delta. Node n = k*substeps + j lies j*h into interval k
    (h = delta/substeps); from the interval's start (P, theta_k, v_k), at tau = j*h,
      p = P + exp(i theta_k) tau (v_k I0(omega tau) + a tau I1(omega tau)),
      theta = theta_k + omega tau,  v = v_k + a tau.
    """
    K, s = problem["intervals"], problem["substeps"]
    h = problem["delta"] / s
    st = problem["state"]
    p = complex(st["px"], st["py"])
    theta, v = st["theta"], st["v"]
    pos, heading, speed = [p], [theta], [v]
    tau = h * np.arange(1, s + 1)
    for k in range(K):
        a, omega = x[2 * k], x[2 * k + 1]
        i0, i1 = _moment_integrals(omega * tau)
        along = p + np.exp(1j * theta) * tau * (v * i0 + a * tau * i1)
        pos.extend(along)
        heading.extend(theta + omega * tau)
        speed.extend(v + a * tau)
        p, theta, v = along[-1], theta + omega * tau[-1], v + a * tau[-1]
    pos = np.array(pos)
    return np.column_stack([pos.real, pos.imag]), np.array(heading), np.array(speed)


def _track(value):
    return np.array(value, dtype=float).reshape(-1, 2)


def _rotate(rotation, vector):
    """vector [2] or [n, 2] turned by the unit (cos, sin) rows of rotation [n, 2]."""
    c, s = rotation[:, 0], rotation[:, 1]
    v = np.broadcast_to(vector, rotation.shape)
    return np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]])


def evaluate(document, x):
    """Cost (23) of the file's problem at x and its terms, and the constraint values."""
    if document.get("schema") != SCHEMA:
        raise BadInput(f'schema: expected "{SCHEMA}"')
    problem = document["problem"]
    if problem.get("zone_detour", "none") != "none":
        raise BadInput("problem.zone_detour: the reference does not implement zone detours")
    K, s, delta = problem["intervals"], problem["substeps"], problem["delta"]
    x = np.asarray(x, dtype=float)
    if x.shape != (2 * K,):
        raise BadInput(f"x: expected {2 * K} numbers, got {x.size}")
    w = problem["weights"]
    alpha, beta, mu, gamma = w["alpha"], w["beta"], w["mu"], w["gamma"]
    rho, rate = w.get("consistency", 0.0), w.get("control_rate", 0.0)
    lim = problem["limits"]
    N = problem["num_agents"]
    nodes = K * s + 1
    pos, heading, speed = states(problem, x)

    # Trapezoid rule on the nodes, spacing h: the integral of (23) over [t_c, t_c + Tp].
    h = delta / s
    quad = np.full(nodes, h)
    quad[0] = quad[-1] = h / 2

    rotation = np.array(problem["offset_rotation"]) if "offset_rotation" in problem else None

    def turned(v):
        return np.broadcast_to(v, (nodes, 2)) if rotation is None else _rotate(rotation, v)

    reference = _track(problem["reference"])
    others = _track(problem["others_sum"])

    # (21): alpha sum_j ||p_i - p^_j - p_ij^d||^2 ...
    formation = 0.0
    for nb in problem["neighbors"]:
        gap = pos - _track(nb["positions"]) - turned(np.array(nb["offset"], dtype=float))
        formation += alpha * np.dot(quad, np.sum(gap * gap, axis=1))
    # ... + beta ||(p_i + sum_{j != i} p^_j) / N - p_O^d||^2, or the scenario's variant of it.
    term = problem.get("centroid_term", "paper")
    if term == "paper":
        miss = (pos + others) / N - reference
    elif term == "slot":
        miss = pos - reference - turned(np.array(problem["slot"], dtype=float))
    elif term == "own-share":
        own = _track(problem["own_track"])
        miss = pos - own + ((own + others) / N - reference)
    else:
        raise BadInput(f"problem.centroid_term: unknown {term!r}")
    centroid = beta * np.dot(quad, np.sum(miss * miss, axis=1))
    consistency = 0.0
    if rho != 0.0:
        dev = pos - _track(problem["own_track"])
        consistency = rho * np.dot(quad, np.sum(dev * dev, axis=1))

    a, omega = x[0::2], x[1::2]
    control = gamma * delta * np.sum((a / lim["a_max"]) ** 2 + (omega / lim["omega_max"]) ** 2)
    control_rate = 0.0
    if rate != 0.0:
        prev = problem["previous_control"]
        da = np.diff(np.concatenate([[prev[0]], a])) / lim["a_max"]
        dw = np.diff(np.concatenate([[prev[1]], omega])) / lim["omega_max"]
        control_rate = rate * delta * np.sum(da * da + dw * dw)

    # (28)-(29) at nodes 1..K*substeps (node 0 is measured: no control moves it), every zone.
    zones = problem["zones"]
    penalty = 0.0
    if problem["zone_model"] == "paper-penalty":
        for z in zones:
            los = np.array(z["center"], dtype=float) - pos[1:]
            d = np.hypot(los[:, 0], los[:, 1])
            sigma = np.angle(np.exp(1j * (heading[1:] - np.arctan2(los[:, 1], los[:, 0]))))
            on = (d < z["d_safe"]) & (np.abs(sigma) < np.pi / 2)
            penalty += float(np.sum(np.where(on, mu * np.cos(sigma) / (d * d), 0.0)))

    # (26): v_min <= v <= v_max at every interval's end (v is linear within one).
    v_end = speed[s::s]
    airspeed = np.column_stack([lim["v_min"] - v_end, v_end - lim["v_max"]]).ravel()
    clearance = np.zeros(0)
    if problem["zone_model"] == "clearance-constraint" and zones:
        # R + margin - ||p_n - centre|| <= 0, row (n-1)*Z + z, nodes n = 1..K*substeps.
        centres = np.array([z["center"] for z in zones], dtype=float)
        radii = np.array([z["radius"] for z in zones], dtype=float)
        dist = np.linalg.norm(pos[1:, None, :] - centres[None, :, :], axis=2)
        clearance = (radii[None, :] + problem["zone_margin"] - dist).ravel()

    terms = {
        "formation": float(formation),
        "centroid": float(centroid),
        "control": float(control),
        "penalty": float(penalty),
        "consistency": float(consistency),
        "control_rate": float(control_rate),
    }
    return {
        "cost": sum(terms.values()),
        **terms,
        "airspeed": airspeed.tolist(),
        "clearance": clearance.tolist(),
    }


def named_point(document, name):
    """The file's start, recorded or best_known point."""
    if name == "start":
        return document["start"]
    if name in ("recorded", "best_known"):
        return document[name]["x"]
    raise BadInput(f"--x: unknown point {name!r}; expected start, recorded, best_known or JSON")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", help="an etdmpc.fhocp/1 JSON file")
    parser.add_argument(
        "--x",
        default="best_known",
        help="start, recorded, best_known (default), a JSON array of 2K numbers, or @file.json",
    )
    parser.add_argument("--constraints", action="store_true", help="print c(x) too")
    args = parser.parse_args(argv)
    try:
        try:
            with open(args.file) as f:
                document = json.load(f)
        except (OSError, ValueError) as e:
            raise BadInput(f"{args.file}: cannot read ({e})")
        if args.x.startswith("@"):
            try:
                with open(args.x[1:]) as f:
                    x = json.load(f)
            except (OSError, ValueError) as e:
                raise BadInput(f"--x: cannot read {args.x[1:]} ({e})")
        elif args.x.lstrip().startswith("["):
            try:
                x = json.loads(args.x)
            except ValueError as e:
                raise BadInput(f"--x: malformed JSON ({e})")
        else:
            x = named_point(document, args.x)
        result = evaluate(document, x)
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"cost {result['cost']!r}")
    for name in ("formation", "centroid", "control", "penalty", "consistency", "control_rate"):
        print(f"{name} {result[name]!r}")
    if args.constraints:
        print("airspeed " + json.dumps(result["airspeed"]))
        print("clearance " + json.dumps(result["clearance"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())

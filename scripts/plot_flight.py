#!/usr/bin/env python3
"""Figures like the paper's (Fig. 4-9) from rectifier_replay's CSVs and summaries.

  plot_flight.py inputs   FLIGHT.csv                      -o fig4.png   # pilot vs rectified
  plot_flight.py box      A.csv B.csv ...                 -o fig5.png   # 3-D, inside the box
  plot_flight.py tube     A.csv B.csv ...                 -o fig6.png   # from above, two circles
  plot_flight.py obstacle A.csv B.csv ...                 -o fig7.png   # around the obstacle
  plot_flight.py expertise A.yaml B.yaml ... [--compare C.yaml ...] -o fig8.png

Trajectories use the simulator's ground truth when the CSV has it (truth_x_m, ...), else the
rectifier's estimate, and only the ARMED part of each flight. The geometry comes from the
scenario file (--scenario-file, default config/scenarios/<scenario>.yaml next to this script).
A flight's label is the `label` of its summary (FLIGHT.yaml beside FLIGHT.csv) or its file
name. Needs only numpy, yaml and matplotlib (Debian's python3-matplotlib), Agg backend.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402,F401  (registers the 3-D projection)

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG_DIRS = [os.path.join(HERE, "..", "config", "scenarios")]


def read_csv(path):
    """Columns of a replay CSV as numpy arrays (floats where possible, else strings)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise SystemExit("%s: empty CSV" % path)
        rows = list(reader)
    columns = {}
    for i, name in enumerate(header):
        values = [r[i] if i < len(r) else "" for r in rows]
        try:
            columns[name] = np.array([float(v) if v != "" else math.nan for v in values])
        except ValueError:
            columns[name] = np.array(values)
    columns["_path"] = path
    return columns


def summary_for(csv_path):
    base = os.path.splitext(csv_path)[0]
    for candidate in (base + ".yaml", base + "_summary.yaml"):
        if os.path.exists(candidate):
            with open(candidate) as f:
                return yaml.safe_load(f)
    return None


def label_of(csv_path):
    s = summary_for(csv_path)
    if s and s.get("label"):
        return str(s["label"])
    return os.path.splitext(os.path.basename(csv_path))[0]


def armed(c):
    return c["mode"] == "ARMED"


def inside(c):
    """Per tick: every constraint holds at the estimate (h of every h_* column >= 0)."""
    hs = [v for k, v in c.items() if k.startswith("h_")]
    if not hs:
        return np.ones(len(c["t_s"]), dtype=bool)
    with np.errstate(invalid="ignore"):
        return np.all(np.vstack(hs) >= 0.0, axis=0)


def trajectory(c):
    """x, y, z [m] while ARMED, from the first tick inside the safe set (before: the takeoff,
    returned separately), ground truth if recorded, else the estimate."""
    mask = armed(c)
    keys = ("truth_x_m", "truth_y_m", "truth_z_m")
    source = "ground truth"
    if not (all(k in c for k in keys) and np.isfinite(c["truth_x_m"][mask]).any()):
        keys, source = ("x_m", "y_m", "z_m"), "estimate"
    entered = np.logical_and(mask, inside(c))
    start = int(np.argmax(entered)) if entered.any() else len(mask)
    flying = mask.copy()
    flying[:start] = False
    approach = mask.copy()
    approach[start + 1:] = False
    return [c[k][flying] for k in keys], [c[k][approach] for k in keys], source


def load_scenario(name, path=None):
    if path is None:
        for d in CONFIG_DIRS:
            candidate = os.path.join(d, name + ".yaml")
            if os.path.exists(candidate):
                path = candidate
                break
    if path is None:
        raise SystemExit("no scenario file for '%s': pass --scenario-file" % name)
    with open(path) as f:
        return yaml.safe_load(f)["scenario"]["constraints"]


def constraints_of(scenario, kind):
    return [c for c in scenario if c["type"] == kind]


def finish(fig, out, title):
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    directory = os.path.dirname(os.path.abspath(out))
    os.makedirs(directory, exist_ok=True)
    temp = out + ".tmp.png"
    fig.savefig(temp, dpi=130, bbox_inches="tight")
    os.replace(temp, out)
    plt.close(fig)
    print("wrote", out)


# ---------------------------------------------------------------------------------------------
# Fig. 4: pilot inputs vs rectified inputs
# ---------------------------------------------------------------------------------------------

def plot_inputs(args):
    c = read_csv(args.csv[0])
    mask = armed(c)
    if not mask.any():
        raise SystemExit("%s: the vehicle was never armed" % args.csv[0])
    t = c["t_s"][mask]
    t = t - t[0]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    channels = [("pilot_roll_rad", "roll_rad", "roll φ [deg]", 180.0 / math.pi),
                ("pilot_pitch_rad", "pitch_rad", "pitch θ [deg]", 180.0 / math.pi),
                ("pilot_thrust_n", "thrust_n", "thrust F [N]", 1.0)]
    for ax, (pilot, rect, ylabel, scale) in zip(axes, channels):
        ax.plot(t, c[pilot][mask] * scale, color="tab:red", lw=1.2, label="pilot (u)")
        ax.plot(t, c[rect][mask] * scale, color="tab:blue", lw=1.0, ls="--",
                label="rectified (û)")
        over = c["overridden"][mask] > 0.5
        if over.any():
            lo, hi = ax.get_ylim()
            ax.fill_between(t, lo, hi, where=over, color="0.85", step="post", lw=0,
                            label="overridden")
            ax.set_ylim(lo, hi)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", ncol=3, fontsize=8)
    axes[-1].set_xlabel("time since arming [s]")
    title = args.title or "Pilot and rectified inputs (Fig. 4): %s" % label_of(args.csv[0])
    finish(fig, args.output, title)


# ---------------------------------------------------------------------------------------------
# Fig. 5: 3-D trajectories inside the box
# ---------------------------------------------------------------------------------------------

def box_edges(lo, hi):
    corners = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    edges = []
    for i, a in enumerate(corners):
        for b in corners[i + 1:]:
            if sum(1 for k in range(3) if a[k] != b[k]) == 1:
                edges.append((a, b))
    return edges


def plot_box(args):
    scenario = load_scenario(args.scenario or "box", args.scenario_file)
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(111, projection="3d")
    first = True
    for b in constraints_of(scenario, "box"):
        for a, e in box_edges(b["min_m"], b["max_m"]):
            ax.plot(*zip(a, e), color="k", lw=1.0, label="virtual box" if first else None)
            first = False
    source = None
    for path in args.csv:
        c = read_csv(path)
        (x, y, z), (ax_, ay, az), source = trajectory(c)
        line, = ax.plot(x, y, z, lw=1.0, label=label_of(path))
        ax.plot(ax_, ay, az, lw=0.6, ls=":", color=line.get_color())
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_zlim(0.0, 1.2)
    ax.set_box_aspect((1.0, 1.0, 0.5), zoom=0.88)
    ax.legend(loc="upper left", fontsize=8)
    title = args.title or ("Trajectories inside the virtual box (Fig. 5, %s)\n"
                           "dotted: takeoff into the box" % source)
    finish(fig, args.output, title)


# ---------------------------------------------------------------------------------------------
# Fig. 6, 7: flights seen from above
# ---------------------------------------------------------------------------------------------

def read_flights(paths):
    """(path, xyz, approach xyz, source) of each CSV, as trajectory() splits it."""
    return [(path,) + tuple(trajectory(read_csv(path))) for path in paths]


def plot_from_above(ax, flights):
    """Each flight's (x, y), dotted before it first entered the safe set, on equal axes with a
    legend; returns the source of the last flight (for the title), None without flights."""
    source = None
    for path, (x, y, _), (ax_, ay, _), source in flights:
        line, = ax.plot(x, y, lw=0.9, label=label_of(path))
        ax.plot(ax_, ay, lw=0.6, ls=":", color=line.get_color())
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    return source


# ---------------------------------------------------------------------------------------------
# Fig. 6: the tube from above
# ---------------------------------------------------------------------------------------------

def plot_tube(args):
    scenario = load_scenario(args.scenario or "tube", args.scenario_file)
    fig, ax = plt.subplots(figsize=(10, 7))
    phi = np.linspace(0.0, 2.0 * math.pi, 400)
    for tube in constraints_of(scenario, "tube"):
        cx, cy = tube["center_xy_m"]
        for r, style, name in ((tube["inner_radius_m"], "-", "inner wall R_min"),
                               (tube["outer_radius_m"], "-", "outer wall R_max")):
            ax.plot(cx + r * np.cos(phi), cy + r * np.sin(phi), "k" + style, lw=1.5,
                    label="%s = %.2f m" % (name, r))
    source = plot_from_above(ax, read_flights(args.csv))
    title = args.title or ("Trajectories in the virtual tube, from above (Fig. 6, %s)\n"
                           "dotted: takeoff into the tube" % source)
    finish(fig, args.output, title)


# ---------------------------------------------------------------------------------------------
# Fig. 7: around the obstacle
# ---------------------------------------------------------------------------------------------

def superellipse(cx, cy, a, b, r, n=400):
    """The curve |x/a|^r + |y/b|^r = 1 about (cx, cy)."""
    t = np.linspace(0.0, 2.0 * math.pi, n)
    c, s = np.cos(t), np.sin(t)
    return (cx + a * np.sign(c) * np.abs(c) ** (2.0 / r),
            cy + b * np.sign(s) * np.abs(s) ** (2.0 / r))


def plot_obstacle(args):
    scenario = load_scenario(args.scenario or "obstacle", args.scenario_file)
    fig, ax = plt.subplots(figsize=(10.5, 7.5))
    flights = read_flights(args.csv)
    heights = np.concatenate([xyz[2] for _, xyz, _, _ in flights]) if flights else np.array([])
    z = float(np.median(heights)) if heights.size else None
    for o in constraints_of(scenario, "super_ellipsoid"):
        cx, cy, cz = o["center_m"]
        a, b, c = o["half_extents_m"]
        d = o["clearance_m"]
        r, n = o["exponent_r"], o["exponent_n"]
        x, y = superellipse(cx, cy, a, b, r)
        ax.fill(x, y, color="0.55", label="obstacle, footprint (r = %g, n = %g)" % (r, n))
        x, y = superellipse(cx, cy, a + d, b + d, r)
        ax.plot(x, y, color="0.4", ls=":", lw=1.0,
                label="h = 0 at its widest (d_s = %.2f m)" % d)
        if z is not None and abs(z - cz) < c + d:
            # The zero set of h at height z: |x/a'|^r + |y/b'|^r = (1 - |dz/c'|^n)^(r/n).
            scale = (1.0 - (abs(z - cz) / (c + d)) ** n) ** (1.0 / n)
            x, y = superellipse(cx, cy, scale * (a + d), scale * (b + d), r)
            ax.plot(x, y, "r--", lw=1.5, label="h = 0 at the flight height z = %.2f m" % z)
    for b in constraints_of(scenario, "box"):
        lo, hi = b["min_m"], b["max_m"]
        ax.plot([lo[0], hi[0], hi[0], lo[0], lo[0]], [lo[1], lo[1], hi[1], hi[1], lo[1]], "k-",
                lw=1.2, label="outer box")
    source = plot_from_above(ax, flights)
    title = args.title or ("Trajectories around the obstacle, from above (Fig. 7, %s)\n"
                           "safety margin: the zero set of the barrier; dotted: takeoff" % source)
    finish(fig, args.output, title)


# ---------------------------------------------------------------------------------------------
# Fig. 8, 9: expertise per pilot
# ---------------------------------------------------------------------------------------------

CHANNELS = [("roll_rad2", "roll [rad²]"), ("pitch_rad2", "pitch [rad²]"),
            ("thrust_n2", "thrust [N²]"), ("total_acceleration_m2ps4", "total, on û − u [(m/s²)²]")]


def read_summaries(paths):
    out = []
    for p in paths:
        with open(p) as f:
            s = yaml.safe_load(f)
        label = s.get("label") or os.path.splitext(os.path.basename(p))[0]
        out.append((label, s["summary"]["expertise"], s))
    return out


#: Values below this count as zero (a never-overridden channel; the PWM round trip leaves
#: ~1e-34 N² on the thrust channel of a pilot overridden only horizontally).
ZERO = 1e-20


def plot_expertise(args):
    flights = read_summaries(args.summaries)
    compare = read_summaries(args.compare) if args.compare else []
    by_label = {label: e for label, e, _ in compare}
    labels = [label for label, _, _ in flights]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    x = np.arange(len(labels))
    width = 0.38 if compare else 0.6
    name = args.name or (flights[0][2].get("scenario", "") if flights else "")
    other = args.compare_name or (compare[0][2].get("scenario", "") if compare else "")
    sets = [(flights and [e for _, e, _ in flights], -width / 2 if compare else 0.0, "tab:blue",
             name)]
    if compare:
        sets.append(([by_label.get(label) for label in labels], width / 2, "tab:orange", other))
    for ax, (key, ylabel) in zip(axes.flat, CHANNELS):
        positive = []
        for values, offset, color, legend in sets:
            v = np.array([e[key] if e else math.nan for e in values], dtype=float)
            shown = np.where(v > ZERO, v, math.nan)
            positive += list(shown[np.isfinite(shown)])
            ax.bar(x + offset, shown, width, color=color, label=legend)
            for xi, value in zip(x + offset, v):
                if np.isfinite(value) and value > ZERO:
                    ax.annotate("%.2g" % value, (xi, value), ha="center", va="bottom", fontsize=7)
        ax.set_yscale("log")
        if positive:
            ax.set_ylim(min(positive) / 5.0, max(positive) * 5.0)
        lo = ax.get_ylim()[0]
        for values, offset, _, _ in sets:
            for xi, e in zip(x + offset, values):
                if e is not None and e[key] <= ZERO:
                    ax.annotate("0", (xi, lo * 1.15), ha="center", va="bottom", fontsize=8,
                                annotation_clip=False)
        ax.set_xlim(-0.6, len(labels) - 0.4)
        ax.set_xticks(x)
        ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", which="major", alpha=0.3)
        if compare:
            ax.legend(fontsize=8)
    title = args.title or "Expertise (eq. 21) per pilot: %s (smaller is better)" % name
    finish(fig, args.output, title + "\nlog scale; 0 = never overridden on that channel")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="figure", required=True)
    for name, function, what in (("inputs", plot_inputs, "one flight's CSV"),
                                 ("box", plot_box, "CSVs of box flights"),
                                 ("tube", plot_tube, "CSVs of tube flights"),
                                 ("obstacle", plot_obstacle, "CSVs of obstacle flights")):
        p = sub.add_parser(name)
        p.add_argument("csv", nargs="+", help=what)
        p.add_argument("-o", "--output", required=True, help="PNG to write")
        p.add_argument("--title")
        p.add_argument("--scenario", help="scenario name for its file (default: the figure's)")
        p.add_argument("--scenario-file", help="a config/scenarios/*.yaml file")
        p.set_defaults(function=function)
    p = sub.add_parser("expertise")
    p.add_argument("summaries", nargs="+", help="rectifier_replay --summary files")
    p.add_argument("--compare", nargs="+", help="summaries of the same pilots elsewhere")
    p.add_argument("--name", help="legend name of the first set (default: its scenario)")
    p.add_argument("--compare-name", help="legend name of the --compare set")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--title")
    p.set_defaults(function=plot_expertise)
    args = parser.parse_args(argv)
    for attr in ("csv", "summaries"):
        for path in getattr(args, attr, None) or []:
            if not os.path.exists(path):
                raise SystemExit("plot_flight.py: %s: no such file" % path)
    args.function(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())

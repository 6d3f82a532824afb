#!/usr/bin/env python3
"""A progress report per pilot from the training log.

  training_report.py --db lab.sqlite [--pilot NAME] [--since DATE] [--curriculum FILE]
                     -o report.html [--csv rounds.csv]

Writes one self-contained HTML page (the plots are embedded PNGs): for each pilot the level in
the curriculum and what they still need, the expertise of eq. (21) over the rounds per scenario,
the overrides per round, the closest approach per constraint, and a table of the rounds; and the
same rounds as CSV (beside the page, report.csv, unless --csv says where) for your own tools.
Reads the file read-only, so it can run while rectifier_node writes it. Needs Debian's
python3-matplotlib and python3-yaml.
"""
import argparse
import base64
import csv
import datetime
import html
import io
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import training_data  # noqa: E402

CSV_COLUMNS = [
    "pilot",
    "vehicle",
    "scenario",
    "session_id",
    "number",
    "started_at",
    "ended_at",
    "ending",
    "duration_s",
    "armed_s",
    "airborne_s",
    "expertise_acceleration_m2ps4",
    "expertise_roll_rad2",
    "expertise_pitch_rad2",
    "expertise_thrust_n2",
    "override_share",
    "override_threshold_mps2",
    "mean_deviation_mps2",
    "max_deviation_mps2",
    "deepest_excursion_m",
    "deepest_constraint",
    "failsafes",
    "failsafes_pose_lost",
    "failsafes_joystick_lost",
    "failsafes_rectifier_failed",
    "failsafes_link_lost",
    "relaxed_steps",
    "failed_steps",
    "config_digest",
    "source",
]

CLOSEST_APPROACH_TOP_CM = 30.0

COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]

CSS = """
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1100px; }
h1 { font-size: 1.6em; } h2 { border-bottom: 2px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; margin: .5em 0 1.5em; font-size: .85em; }
th, td { border: 1px solid #ccc; padding: .25em .5em; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
tr.bad td { background: #fde8e8; } tr.skip td { color: #999; }
.level { font-size: 1.05em; margin: .5em 0; } .passed { color: #2a7a2a; } .todo { color: #a05a00; }
.note { color: #666; font-size: .85em; } img { max-width: 100%; }
"""


def csv_rows(rounds):
    """The CSV rows: CSV_COLUMNS, then min_h_<constraint>_<unit> for every constraint seen."""
    names = []
    for r in rounds:
        for c in r["constraints"]:
            key = "min_h_%s_%s" % (c["name"], c["unit"].replace("/", "p"))
            if key not in names:
                names.append(key)
    header = CSV_COLUMNS + names
    rows = []
    for r in rounds:
        row = [r.get(k, "") for k in CSV_COLUMNS]
        by_key = {
            "min_h_%s_%s" % (c["name"], c["unit"].replace("/", "p")): c["min_h"]
            for c in r["constraints"]
        }
        row += ["" if by_key.get(k) is None else by_key[k] for k in names]
        rows.append(row)
    return header, rows


def write_csv(path, rounds):
    header, rows = csv_rows(rounds)
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    os.replace(tmp, path)


def png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def pilot_figure(pilot, rounds, curriculum):
    """Three panels over the pilot's rounds: eq. (21), overrides, closest approach."""
    x = list(range(1, len(rounds) + 1))
    scenarios = sorted({r["scenario"] for r in rounds})
    colour = {s: COLOURS[i % len(COLOURS)] for i, s in enumerate(scenarios)}
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True)
    ax = axes[0]
    for s in scenarios:
        pts = [(i, r) for i, r in zip(x, rounds) if r["scenario"] == s]
        ax.plot(
            [i for i, _ in pts],
            [r["expertise_acceleration_m2ps4"] for _, r in pts],
            "-o",
            color=colour[s],
            label=s,
            ms=5,
        )
        skipped = [(i, r) for i, r in pts if not training_data.counted(r)]
        ax.plot(
            [i for i, _ in skipped],
            [r["expertise_acceleration_m2ps4"] for _, r in skipped],
            "o",
            mfc="white",
            mec=colour[s],
            ms=7,
        )
    if curriculum:
        for level in curriculum["levels"]:
            s = training_data.scenario_name(level)
            if s in colour:
                ax.axhline(level["pass"]["max_expertise"], color=colour[s], ls="--", lw=1)
    failsafe = [(i, r) for i, r in zip(x, rounds) if r["failsafes"] > 0]
    if failsafe:
        top = max(r["expertise_acceleration_m2ps4"] for r in rounds)
        ax.plot([i for i, _ in failsafe], [top * 1.05] * len(failsafe), "rx", ms=8, label="failsafe")
    ax.set_ylabel("expertise, eq. (21)\n[(m/s²)²], lower is better")
    ax.set_ylim(bottom=0)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("%s: %d rounds (dashed: the curriculum's pass mark; hollow: not counted)" % (pilot, len(rounds)), fontsize=10)
    ax.grid(alpha=0.3)

    ax = axes[1]
    ax.bar(x, [100 * r["override_share"] for r in rounds], color=[colour[r["scenario"]] for r in rounds])
    ax.set_ylabel("steps overridden [%%]\n(‖û−u‖ > %.2g m/s²)" % rounds[0]["override_threshold_mps2"])
    ax.grid(alpha=0.3, axis="y")
    twin = ax.twinx()
    twin.plot(x, [r["mean_deviation_mps2"] for r in rounds], "k.-", lw=1, label="mean ‖û−u‖")
    twin.set_ylabel("mean ‖û−u‖ [m/s²]")
    twin.set_ylim(bottom=0)
    twin.legend(loc="upper right", fontsize=8)

    ax = axes[2]
    names = []
    for r in rounds:
        for c in r["constraints"]:
            if c["unit"] == "m" and c["name"] not in names:
                names.append(c["name"])
    for j, name in enumerate(names):
        xs, ys = [], []
        for i, r in zip(x, rounds):
            for c in r["constraints"]:
                if c["name"] == name and c["engaged"] and c["min_h"] is not None:
                    xs.append(i)
                    ys.append(100 * c["min_h"])
        ax.plot(xs, ys, "-o", ms=3, lw=1, color=COLOURS[j % len(COLOURS)], label=name)
    # Farther than CLOSEST_APPROACH_TOP_CM from a wall is far: the axis stops there.
    bottom = min(ax.get_ylim()[0], -1.0)
    ax.set_ylim(bottom, min(ax.get_ylim()[1], CLOSEST_APPROACH_TOP_CM))
    ax.axhline(0.0, color="r", lw=1)
    ax.axhspan(bottom, 0.0, color="r", alpha=0.06)
    ax.set_ylabel("closest approach, min h [cm]\n(below 0: outside)")
    ax.set_xlabel("round")
    ax.grid(alpha=0.3)
    if names:
        ax.legend(loc="upper right", fontsize=7, ncol=min(4, len(names)))
    fig.tight_layout()
    return png(fig)


def fmt(v, spec):
    return "" if v is None else spec % v


def round_table(rounds):
    head = (
        "<tr><th>#</th><th class=l>started (UTC)</th><th class=l>scenario</th><th>length [s]</th>"
        "<th>airborne [s]</th><th>expertise</th><th>overridden</th><th>mean ‖û−u‖</th>"
        "<th>deepest excursion</th><th>failsafes</th><th class=l>ending</th>"
        "<th class=l>config</th></tr>"
    )
    rows = []
    for i, r in enumerate(rounds, 1):
        cls = "skip" if not training_data.counted(r) else (
            "bad" if r["failsafes"] or r["ending"] == "emergency stop" else "")
        deepest = "%.1f cm %s" % (100 * r["deepest_excursion_m"], r["deepest_constraint"]) if r["deepest_constraint"] else "inside"
        rows.append(
            "<tr class='%s'><td>%d</td><td class=l>%s</td><td class=l>%s</td><td>%.1f</td>"
            "<td>%.1f</td><td>%.3g</td><td>%.1f %%</td><td>%.2f</td><td>%s</td><td>%d</td>"
            "<td class=l>%s</td><td class=l>%s</td></tr>"
            % (
                cls,
                i,
                html.escape(r["started_at"][:19].replace("T", " ")),
                html.escape(r["scenario"]),
                r["duration_s"],
                r["airborne_s"],
                r["expertise_acceleration_m2ps4"],
                100 * r["override_share"],
                r["mean_deviation_mps2"],
                html.escape(deepest),
                r["failsafes"],
                html.escape(r["ending"]),
                html.escape(r["config_digest"][:8]),
            )
        )
    return "<table>%s%s</table>" % (head, "".join(rows))


def level_html(curriculum, rounds):
    levels, current = training_data.progress(curriculum, rounds)
    if current >= len(levels):
        head = "<p class='level passed'>Level: every level of <b>%s</b> passed.</p>" % html.escape(curriculum["name"])
    else:
        head = "<p class='level todo'>Level %d of %d in <b>%s</b>: <b>%s</b> (scenario %s) &mdash; needs %s.</p>" % (
            current + 1,
            len(levels),
            html.escape(curriculum["name"]),
            html.escape(levels[current]["name"]),
            html.escape(levels[current]["scenario"]),
            html.escape(training_data.still_needs(levels[current])),
        )
    rows = "".join(
        "<tr><td class=l>%d. %s</td><td class=l>%s</td><td>%d</td><td class='l %s'>%s</td></tr>"
        % (
            i + 1,
            html.escape(l["name"]),
            html.escape(l["scenario"]),
            l["rounds"],
            "passed" if l["passed"] else "todo",
            html.escape(training_data.still_needs(l)),
        )
        for i, l in enumerate(levels)
    )
    table = (
        "<table><tr><th class=l>level</th><th class=l>scenario</th><th>rounds</th>"
        "<th class=l>status</th></tr>%s</table>" % rows
    )
    return head + table


def render(rounds, curriculum, title, filters, csv_name):
    """The page as text."""
    pilots = []
    for r in rounds:
        if r["pilot"] not in pilots:
            pilots.append(r["pilot"])
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>%s</title><style>%s</style></head><body>"
        % (html.escape(title), CSS),
        "<h1>%s</h1>" % html.escape(title),
        "<p class=note>%s; generated %s. %d rounds of %d pilot(s). The same rounds as CSV: %s. "
        "Expertise is eq. (21), &int;&Vert;&ucirc;&minus;u&Vert;&sup2;dt / T over the armed time "
        "(0 for a pilot the rectifier never corrects). Rounds that were interrupted or stopped "
        "while armed are shown hollow and grey and are not counted.</p>"
        % (html.escape(filters), now, len(rounds), len(pilots), html.escape(csv_name)),
    ]
    if not rounds:
        parts.append("<p>No rounds match.</p>")
    summary = []
    for pilot in pilots:
        mine = [r for r in rounds if r["pilot"] == pilot]
        level = ""
        if curriculum:
            levels, current = training_data.progress(curriculum, mine)
            level = "all passed" if current >= len(levels) else "%d. %s" % (current + 1, levels[current]["name"])
        summary.append(
            "<tr><td class=l><a href='#%s'>%s</a></td><td>%d</td><td class=l>%s</td><td class=l>%s</td></tr>"
            % (html.escape(pilot), html.escape(pilot), len(mine), html.escape(mine[-1]["started_at"][:10]), html.escape(level))
        )
    if summary:
        parts.append(
            "<table><tr><th class=l>pilot</th><th>rounds</th><th class=l>last round</th>"
            "<th class=l>level</th></tr>%s</table>" % "".join(summary)
        )
    for pilot in pilots:
        mine = [r for r in rounds if r["pilot"] == pilot]
        parts.append("<h2 id='%s'>%s</h2>" % (html.escape(pilot), html.escape(pilot)))
        if curriculum:
            parts.append(level_html(curriculum, mine))
        parts.append("<img alt='progress of %s' src='data:image/png;base64,%s'>" % (html.escape(pilot), pilot_figure(pilot, mine, curriculum)))
        parts.append(round_table(mine))
    parts.append("</body></html>")
    return "\n".join(parts)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--db", required=True, help="the training log (SQLite)")
    p.add_argument("--pilot", help="only this pilot")
    p.add_argument("--since", help="only rounds started on or after this date (YYYY-MM-DD[THH:MM])")
    p.add_argument("--curriculum", help="show each pilot's level in this curriculum")
    p.add_argument("-o", "--output", required=True, help="the HTML page")
    p.add_argument("--csv", help="the CSV (default: the page's name with .csv)")
    p.add_argument("--title", default="Pilot training report")
    a = p.parse_args(argv)
    if a.since:
        try:
            datetime.datetime.fromisoformat(a.since)
        except ValueError:
            print("training_report: --since must be a date like 2026-05-01 (got %s)" % a.since, file=sys.stderr)
            return 1
    if not os.path.exists(a.db):
        print("training_report: %s: no such file" % a.db, file=sys.stderr)
        return 1
    curriculum = None
    if a.curriculum:
        try:
            curriculum = training_data.load_curriculum(a.curriculum)
        except training_data.CurriculumError as e:
            print("training_report: %s" % e, file=sys.stderr)
            return 1
    rounds = training_data.load_rounds(a.db, pilot=a.pilot, since=a.since)
    csv_path = a.csv or os.path.splitext(a.output)[0] + ".csv"
    filters = "database %s" % a.db
    if a.pilot:
        filters += ", pilot %s" % a.pilot
    if a.since:
        filters += ", since %s" % a.since
    page = render(rounds, curriculum, a.title, filters, os.path.basename(csv_path))
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, a.output)
    write_csv(csv_path, rounds)
    print("training_report: %d rounds -> %s, %s" % (len(rounds), a.output, csv_path))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The training log as the report and the launch files read it: rounds from the SQLite file
rectifier_node writes (include/cbf_teleop/training/training_log.h has the schema), the
curriculum a trainer writes, and where each pilot stands in it.

A curriculum file (every key checked; a bad file names the key and the rule):

    curriculum:
      name: Crazyflie basics            # optional, shown in the report
      levels:                           # in order; a pilot is at the first not yet passed
        - name: box                     # optional, default: the scenario
          scenario: box                 # config/scenarios/box.yaml, or a path (relative to
                                        # this file) of a scenario file of your own
          pass:                         # what passing means; every rule given must hold
            rounds_in_a_row: 3          # this many passing rounds in a row, in [1, 100]
            max_expertise: 0.5          # eq. (21) total [(m/s^2)^2] at most this
            max_override_share: 0.1     # optional: overridden steps at most this share, [0, 1]
            max_excursion_m: 0.05       # optional: deepest excursion outside at most [m]
            no_failsafe: true           # optional (default false): no failsafe in the round
            min_duration_s: 30          # optional (default 0): shorter rounds do not count

Rounds that were interrupted (the node died) or stopped while armed (the node was shut down)
say nothing about the pilot and are not counted; an emergency stop or a failsafe descent is a
round like any other.
"""
import math
import os
import sqlite3

import yaml

NOT_COUNTED = ("in progress", "interrupted", "stopped while armed")

LEVEL_KEYS = {"name", "scenario", "pass"}
PASS_KEYS = {
    "rounds_in_a_row",
    "max_expertise",
    "max_override_share",
    "max_excursion_m",
    "no_failsafe",
    "min_duration_s",
}


class CurriculumError(Exception):
    """A curriculum that does not validate: `errors` lists every "key: rule"."""

    def __init__(self, path, errors):
        super().__init__("%s:\n  %s" % (path, "\n  ".join(errors)))
        self.path = path
        self.errors = errors


def _number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def validate_curriculum(doc):
    """Every violated rule of a parsed curriculum file as "key: rule" (empty when valid)."""
    errors = []
    if not isinstance(doc, dict) or "curriculum" not in doc:
        return ["curriculum: required (a map with `levels`)"]
    for key in doc:
        if key != "curriculum":
            errors.append("%s: unknown key" % key)
    c = doc["curriculum"]
    if not isinstance(c, dict):
        return errors + ["curriculum: must be a map"]
    for key in c:
        if key not in ("name", "levels"):
            errors.append("curriculum.%s: unknown key" % key)
    if "name" in c and not isinstance(c["name"], str):
        errors.append("curriculum.name: must be text")
    levels = c.get("levels")
    if not isinstance(levels, list) or not levels:
        return errors + ["curriculum.levels: must be a non-empty list"]
    names = set()
    for i, level in enumerate(levels):
        where = "curriculum.levels[%d]" % i
        if not isinstance(level, dict):
            errors.append("%s: must be a map" % where)
            continue
        for key in level:
            if key not in LEVEL_KEYS:
                errors.append("%s.%s: unknown key" % (where, key))
        scenario = level.get("scenario")
        if not isinstance(scenario, str) or not scenario:
            errors.append("%s.scenario: required, a scenario name or file" % where)
        name = level.get("name", scenario)
        if not isinstance(name, str) or not name:
            errors.append("%s.name: must be text" % where)
        elif name in names:
            errors.append("%s.name: '%s' is used by an earlier level" % (where, name))
        else:
            names.add(name)
        rules = level.get("pass")
        if not isinstance(rules, dict):
            errors.append("%s.pass: required, a map of rules" % where)
            continue
        where += ".pass"
        for key in rules:
            if key not in PASS_KEYS:
                errors.append("%s.%s: unknown key (one of %s)" % (where, key, ", ".join(sorted(PASS_KEYS))))
        n = rules.get("rounds_in_a_row")
        if not (isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= 100):
            errors.append("%s.rounds_in_a_row: required, an integer in [1, 100]" % where)
        x = rules.get("max_expertise")
        if not (_number(x) and x >= 0.0):
            errors.append("%s.max_expertise: required, a number >= 0 [(m/s^2)^2]" % where)
        if "max_override_share" in rules:
            x = rules["max_override_share"]
            if not (_number(x) and 0.0 <= x <= 1.0):
                errors.append("%s.max_override_share: must be a number in [0, 1]" % where)
        if "max_excursion_m" in rules:
            x = rules["max_excursion_m"]
            if not (_number(x) and x >= 0.0):
                errors.append("%s.max_excursion_m: must be a number >= 0 [m]" % where)
        if "no_failsafe" in rules and not isinstance(rules["no_failsafe"], bool):
            errors.append("%s.no_failsafe: must be true or false" % where)
        if "min_duration_s" in rules:
            x = rules["min_duration_s"]
            if not (_number(x) and x >= 0.0):
                errors.append("%s.min_duration_s: must be a number >= 0 [s]" % where)
    return errors


def load_curriculum(path):
    """The curriculum in `path` as a dict with `name`, `levels` (each with `name`, `scenario`,
    `scenario_file`, `pass`), or CurriculumError."""
    try:
        with open(path) as f:
            doc = yaml.safe_load(f)
    except OSError as e:
        raise CurriculumError(path, ["cannot be read: %s" % e.strerror])
    except yaml.YAMLError as e:
        raise CurriculumError(path, ["not valid YAML: %s" % e])
    errors = validate_curriculum(doc)
    if errors:
        raise CurriculumError(path, errors)
    c = doc["curriculum"]
    base = os.path.dirname(os.path.abspath(path))
    levels = []
    for level in c["levels"]:
        rules = dict(level["pass"])
        rules.setdefault("no_failsafe", False)
        rules.setdefault("min_duration_s", 0.0)
        levels.append(
            {
                "name": level.get("name", level["scenario"]),
                "scenario": level["scenario"],
                "scenario_file": scenario_file(level["scenario"], base),
                "pass": rules,
            }
        )
    return {"name": c.get("name", os.path.basename(path)), "levels": levels}


def package_config_dir():
    """The package's config/ directory: through rospkg when ROS is set up, else beside this
    script (a source checkout)."""
    try:
        import rospkg

        return os.path.join(rospkg.RosPack().get_path("cbf_teleop"), "config")
    except Exception:  # no ROS environment: the source tree
        return os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "config")


def scenario_file(scenario, base_dir):
    """A level's scenario file: a path (with '/' or ending in .yaml, relative to base_dir) or a
    name in the package's config/scenarios/."""
    if "/" in scenario or scenario.endswith(".yaml"):
        return os.path.normpath(os.path.join(base_dir, scenario))
    return os.path.join(package_config_dir(), "scenarios", scenario + ".yaml")


def scenario_name(level):
    """The scenario name rounds of this level carry (the file's scenario.name)."""
    if "/" not in level["scenario"] and not level["scenario"].endswith(".yaml"):
        return level["scenario"]
    try:
        with open(level["scenario_file"]) as f:
            return yaml.safe_load(f)["scenario"]["name"]
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return level["scenario"]


def load_rounds(db_path, pilot=None, since=None):
    """Rounds of the log, oldest first, as dicts with the columns of round_view and
    `constraints` (a list of dicts: name, unit, engaged, min_h, deepest_excursion,
    time_in_violation_s). `since` is an ISO date or time ("2026-05-01"): rounds started at or
    after it. Opens the file read-only; a missing file has no rounds."""
    if not os.path.exists(db_path):
        return []
    con = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True, timeout=5.0)
    con.row_factory = sqlite3.Row
    try:
        where, args = [], []
        if pilot is not None:
            where.append("pilot = ?")
            args.append(pilot)
        if since is not None:
            where.append("started_at >= ?")
            args.append(since)
        sql = "SELECT * FROM round_view"
        if where:
            sql += " WHERE " + " AND ".join(where)
        sql += " ORDER BY started_at, session_id, number"
        rounds = [dict(r) for r in con.execute(sql, args)]
        for r in rounds:
            r["constraints"] = [
                dict(c)
                for c in con.execute(
                    "SELECT name, unit, engaged, min_h, min_h_t_s, deepest_excursion, "
                    "time_in_violation_s FROM round_constraints WHERE round_id = ? ORDER BY idx",
                    (r["id"],),
                )
            ]
            excursions = [c for c in r["constraints"] if c["unit"] == "m"]
            deepest = max(excursions, key=lambda c: c["deepest_excursion"], default=None)
            r["deepest_excursion_m"] = deepest["deepest_excursion"] if deepest else 0.0
            r["deepest_constraint"] = (
                deepest["name"] if deepest and deepest["deepest_excursion"] > 0 else ""
            )
    finally:
        con.close()
    return rounds


def counted(r):
    """Whether a round says something about the pilot (see the module's doc)."""
    return r["ending"] not in NOT_COUNTED


def round_verdict(r, rules):
    """The rules a round breaks (empty: it passes), as short phrases."""
    broken = []
    if r["duration_s"] < rules["min_duration_s"]:
        broken.append("shorter than %.0f s" % rules["min_duration_s"])
    if r["expertise_acceleration_m2ps4"] > rules["max_expertise"]:
        broken.append(
            "expertise %.3g > %.3g" % (r["expertise_acceleration_m2ps4"], rules["max_expertise"])
        )
    if "max_override_share" in rules and r["override_share"] > rules["max_override_share"]:
        broken.append(
            "overridden %.1f %% > %.1f %%"
            % (100 * r["override_share"], 100 * rules["max_override_share"])
        )
    if "max_excursion_m" in rules and r["deepest_excursion_m"] > rules["max_excursion_m"]:
        broken.append(
            "excursion %.1f cm > %.1f cm"
            % (100 * r["deepest_excursion_m"], 100 * rules["max_excursion_m"])
        )
    if rules["no_failsafe"] and r["failsafes"] > 0:
        broken.append("%d failsafe(s)" % r["failsafes"])
    if r["ending"] == "emergency stop":
        broken.append("emergency stop")
    return broken


def progress(curriculum, rounds):
    """Where a pilot (all of `rounds` are theirs, oldest first) stands: a list with one dict per
    level (name, scenario, passed, streak, needed, rounds, last_verdict, passed_at) and the index
    of the current level (the first not passed; len(levels) when all are)."""
    levels = []
    current = None
    for i, level in enumerate(curriculum["levels"]):
        name = scenario_name(level)
        rules = level["pass"]
        mine = [r for r in rounds if r["scenario"] == name and counted(r)]
        streak, passed_at, last = 0, None, None
        for r in mine:
            last = round_verdict(r, rules)
            streak = 0 if last else streak + 1
            if streak >= rules["rounds_in_a_row"] and passed_at is None:
                passed_at = r["started_at"]
        passed = passed_at is not None
        levels.append(
            {
                "name": level["name"],
                "scenario": name,
                "passed": passed,
                "passed_at": passed_at,
                "streak": streak,
                "needed": rules["rounds_in_a_row"],
                "rounds": len(mine),
                "last_verdict": last,
            }
        )
        if not passed and current is None:
            current = i
    return levels, len(levels) if current is None else current


def still_needs(level):
    """What a pilot still needs for a level, in words."""
    if level["passed"]:
        return "passed (%s)" % level["passed_at"][:10]
    more = level["needed"] - level["streak"]
    text = "%d more passing round%s in a row (%d of %d so far)" % (
        more, "" if more == 1 else "s", level["streak"], level["needed"])
    if level["rounds"] == 0:
        return "%d passing round%s in a row; not flown yet" % (
            level["needed"], "" if level["needed"] == 1 else "s")
    if level["last_verdict"]:
        text += "; last round: " + ", ".join(level["last_verdict"])
    return text

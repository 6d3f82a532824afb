#!/usr/bin/env python3
"""The scenario a pilot flies next, by the curriculum and the training log.

  training_next.py --db lab.sqlite --pilot ada --curriculum course.yaml            # its name
  training_next.py --db lab.sqlite --pilot ada --curriculum course.yaml --print file
  training_next.py --db lab.sqlite --pilot ada --curriculum course.yaml --print scenario

`--print scenario` writes the scenario's map (what is under `scenario:` in its file) as YAML:
what the launch files load as the `scenario` parameter with scenario:=next
(<param type="yaml" command="...">). The current level is the first the pilot has not passed;
a pilot who passed them all flies the last. A bad curriculum names the key and the rule and
exits 1.
"""
import argparse
import os
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import training_data  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--db", required=True, help="the training log (SQLite); may not exist yet")
    p.add_argument("--pilot", required=True)
    p.add_argument("--curriculum", required=True)
    p.add_argument("--print", dest="what", choices=("name", "file", "scenario"), default="name")
    a = p.parse_args(argv)
    try:
        curriculum = training_data.load_curriculum(a.curriculum)
    except training_data.CurriculumError as e:
        print("training_next: %s" % e, file=sys.stderr)
        return 1
    rounds = training_data.load_rounds(a.db, pilot=a.pilot)
    levels, current = training_data.progress(curriculum, rounds)
    if current >= len(levels):
        current = len(levels) - 1
        print(
            "training_next: %s has passed every level of %s; flying the last again"
            % (a.pilot, curriculum["name"]),
            file=sys.stderr,
        )
    level = curriculum["levels"][current]
    print(
        "training_next: %s: level %d of %d (%s): %s"
        % (a.pilot, current + 1, len(levels), level["name"], training_data.still_needs(levels[current])),
        file=sys.stderr,
    )
    if a.what == "name":
        print(training_data.scenario_name(level))
    elif a.what == "file":
        print(level["scenario_file"])
    else:
        try:
            with open(level["scenario_file"]) as f:
                doc = yaml.safe_load(f)
            scenario = doc["scenario"]
        except (OSError, KeyError, TypeError, yaml.YAMLError) as e:
            print(
                "training_next: %s (level %s): not a scenario file: %s"
                % (level["scenario_file"], level["name"], e),
                file=sys.stderr,
            )
            return 1
        sys.stdout.write(yaml.safe_dump(scenario, default_flow_style=False, sort_keys=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The curriculum, the levels and the report, on rounds made up here (the database side is
tested in C++: test/training/test_simulated_rounds.cpp writes a log and runs these scripts on
it)."""
import csv
import os
import sys

import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import training_data  # noqa: E402
import training_report  # noqa: E402

GOOD = {
    "curriculum": {
        "name": "basics",
        "levels": [
            {"scenario": "box", "pass": {"rounds_in_a_row": 2, "max_expertise": 0.05,
                                         "no_failsafe": True, "min_duration_s": 30}},
            {"name": "the tube", "scenario": "tube",
             "pass": {"rounds_in_a_row": 1, "max_expertise": 0.05, "max_override_share": 0.05,
                      "max_excursion_m": 0.02}},
        ],
    }
}


def write(tmp_path, doc, name="c.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc)
    return str(path)


def a_round(n, scenario="box", expertise=0.01, share=0.0, excursion=0.0, failsafes=0,
            ending="disarmed", duration=40.0, pilot="ada"):
    return {
        "id": n, "session_id": 1, "number": n, "pilot": pilot, "vehicle": "cf1",
        "scenario": scenario, "started_at": "2026-05-%02dT09:00:00.000Z" % n,
        "ended_at": "2026-05-%02dT09:00:40.000Z" % n, "ending": ending, "duration_s": duration,
        "armed_s": duration, "airborne_s": duration - 2, "expertise_acceleration_m2ps4": expertise,
        "expertise_roll_rad2": 0.0, "expertise_pitch_rad2": 0.0, "expertise_thrust_n2": 0.0,
        "override_share": share, "override_threshold_mps2": 0.2, "mean_deviation_mps2": 0.1,
        "max_deviation_mps2": 1.0, "deepest_excursion_m": excursion,
        "deepest_constraint": "box/z_min" if excursion > 0 else "", "failsafes": failsafes,
        "failsafes_pose_lost": 0, "failsafes_joystick_lost": failsafes,
        "failsafes_rectifier_failed": 0, "failsafes_link_lost": 0, "relaxed_steps": 0,
        "failed_steps": 0, "config_digest": "0123456789abcdef", "source": "test",
        "constraints": [
            {"name": "box/z_min", "unit": "m", "engaged": 1, "min_h": 0.1 - excursion * 11,
             "min_h_t_s": 1.0, "deepest_excursion": excursion, "time_in_violation_s": 0.0},
            {"name": "speed", "unit": "m/s", "engaged": 1, "min_h": 0.2, "min_h_t_s": 2.0,
             "deepest_excursion": 0.0, "time_in_violation_s": 0.0},
        ],
    }


def test_a_good_curriculum_loads(tmp_path):
    c = training_data.load_curriculum(write(tmp_path, GOOD))
    assert c["name"] == "basics"
    assert [l["name"] for l in c["levels"]] == ["box", "the tube"]
    assert c["levels"][0]["scenario_file"].endswith(os.path.join("scenarios", "box.yaml"))
    assert c["levels"][1]["pass"]["no_failsafe"] is False  # the default


@pytest.mark.parametrize(
    "change, error",
    [
        (lambda d: d["curriculum"].pop("levels"), "curriculum.levels: must be a non-empty list"),
        (lambda d: d["curriculum"]["levels"][0]["pass"].pop("rounds_in_a_row"),
         "curriculum.levels[0].pass.rounds_in_a_row: required, an integer in [1, 100]"),
        (lambda d: d["curriculum"]["levels"][0]["pass"].update(rounds_in_a_row=2.5),
         "curriculum.levels[0].pass.rounds_in_a_row: required, an integer in [1, 100]"),
        (lambda d: d["curriculum"]["levels"][1]["pass"].update(max_expertise=-1),
         "curriculum.levels[1].pass.max_expertise: required, a number >= 0 [(m/s^2)^2]"),
        (lambda d: d["curriculum"]["levels"][1]["pass"].update(max_override_share=5),
         "curriculum.levels[1].pass.max_override_share: must be a number in [0, 1]"),
        (lambda d: d["curriculum"]["levels"][0]["pass"].update(no_failsafe="yes please"),
         "curriculum.levels[0].pass.no_failsafe: must be true or false"),
        (lambda d: d["curriculum"]["levels"][0]["pass"].update(max_expertize=1),
         "curriculum.levels[0].pass.max_expertize: unknown key"),
        (lambda d: d["curriculum"]["levels"][1].update(name="box"),
         "curriculum.levels[1].name: 'box' is used by an earlier level"),
        (lambda d: d["curriculum"]["levels"][0].pop("scenario"),
         "curriculum.levels[0].scenario: required, a scenario name or file"),
        (lambda d: d.update(extra=1), "extra: unknown key"),
    ],
)
def test_a_bad_curriculum_names_the_key_and_the_rule(tmp_path, change, error):
    doc = yaml.safe_load(yaml.safe_dump(GOOD))
    change(doc)
    with pytest.raises(training_data.CurriculumError) as e:
        training_data.load_curriculum(write(tmp_path, doc))
    assert any(x.startswith(error) for x in e.value.errors), e.value.errors


def test_unreadable_curricula_say_why(tmp_path):
    with pytest.raises(training_data.CurriculumError) as e:
        training_data.load_curriculum(str(tmp_path / "missing.yaml"))
    assert "cannot be read" in e.value.errors[0]
    with pytest.raises(training_data.CurriculumError) as e:
        training_data.load_curriculum(write(tmp_path, "curriculum: [unclosed"))
    assert "not valid YAML" in e.value.errors[0]


def test_levels_need_passing_rounds_in_a_row(tmp_path):
    c = training_data.load_curriculum(write(tmp_path, GOOD))
    rounds = [
        a_round(1, expertise=0.01),
        a_round(2, expertise=0.2),          # breaks the streak
        a_round(3, expertise=0.01),
        a_round(4, ending="interrupted"),   # not counted: the streak goes on
        a_round(5, expertise=0.02, duration=10.0),  # too short: breaks it
    ]
    levels, current = training_data.progress(c, rounds)
    assert current == 0
    assert levels[0]["streak"] == 0 and not levels[0]["passed"]
    assert levels[0]["rounds"] == 4
    assert training_data.still_needs(levels[0]).startswith("2 more passing rounds in a row (0 of 2")
    assert "shorter than 30 s" in training_data.still_needs(levels[0])
    rounds += [a_round(6), a_round(7, failsafes=0)]
    levels, current = training_data.progress(c, rounds)
    assert levels[0]["passed"] and levels[0]["passed_at"].startswith("2026-05-07")
    assert current == 1
    assert training_data.still_needs(levels[1]) == "1 passing round in a row; not flown yet"
    rounds += [a_round(8, scenario="tube", excursion=0.03)]
    levels, current = training_data.progress(c, rounds)
    assert current == 1
    assert "excursion 3.0 cm > 2.0 cm" in training_data.still_needs(levels[1])
    rounds += [a_round(9, scenario="tube")]
    levels, current = training_data.progress(c, rounds)
    assert current == 2  # all passed


def test_failsafes_and_emergency_stops_fail_a_round():
    rules = {"min_duration_s": 0, "max_expertise": 1.0, "no_failsafe": True}
    assert training_data.round_verdict(a_round(1, failsafes=1), rules) == ["1 failsafe(s)"]
    assert training_data.round_verdict(a_round(1, ending="emergency stop"), rules) == ["emergency stop"]
    assert training_data.round_verdict(a_round(1), rules) == []


def test_the_report_is_one_page_with_its_csv(tmp_path):
    c = training_data.load_curriculum(write(tmp_path, GOOD))
    rounds = [a_round(n, expertise=0.1 / n) for n in range(1, 6)]
    rounds += [a_round(6, pilot="bob", excursion=0.04, failsafes=1)]
    page = training_report.render(rounds, c, "Lab report", "database x", "r.csv")
    assert page.count("data:image/png;base64,") == 2
    assert "<h2 id='ada'>ada</h2>" in page and "<h2 id='bob'>bob</h2>" in page
    assert "Level 1 of 2" in page or "Level 2 of 2" in page
    assert "4.0 cm box/z_min" in page
    out = tmp_path / "r.csv"
    training_report.write_csv(str(out), rounds)
    with open(out) as f:
        rows = list(csv.reader(f))
    assert rows[0][:3] == ["pilot", "vehicle", "scenario"]
    assert "min_h_box/z_min_m" in rows[0] and "min_h_speed_mps" in rows[0]
    assert len(rows) == 7
    assert rows[6][0] == "bob"


def test_an_empty_log_still_gives_a_page():
    page = training_report.render([], None, "Lab report", "database x", "r.csv")
    assert "No rounds match." in page

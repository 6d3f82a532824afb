#!/usr/bin/env python3
"""Prints every failed test case of a catkin test_results folder, with the last lines of its
failure message, and a closing 'N passed, N failed, N skipped' line. Exits 1 if a test failed
or none ran."""
import pathlib
import sys
import xml.etree.ElementTree as ET


def main(folder):
    passed = failed = skipped = 0
    for path in sorted(pathlib.Path(folder).rglob("*.xml")):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as error:
            print(f"FAILED (unreadable result file) {path}: {error}")
            failed += 1
            continue
        for case in root.iter("testcase"):
            name = f"{case.get('classname')}.{case.get('name')}"
            problem = case.find("failure")
            if problem is None:
                problem = case.find("error")
            if problem is not None:
                failed += 1
                print(f"FAILED {name} ({path.name})")
                # What went wrong, so that a CI log that shows only its tail still says it.
                text = "\n".join(t for t in (problem.get("message"), problem.text) if t)
                text = text.replace("<![CDATA[", "").replace("]]>", "")  # rosunit escapes it
                for line in text.strip().splitlines()[-12:]:
                    print(f"    {line}")
            elif case.find("skipped") is not None:
                skipped += 1
            else:
                passed += 1
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))

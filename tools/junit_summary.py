"""Counts test cases in catkin's JUnit results (each case once: catkin_test_results counts gtest's cases twice,
and every rostest once more for its launch wrapper). Prints 'tests: N passed, N failed, N skipped'; a results file
that cannot be read counts as one failed test."""

import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

passed = failed = skipped = 0
for path in sorted(Path(sys.argv[1]).rglob("*.xml")):
    if path.name.startswith("rostest-"):  # the launch wrapper of a rostest; its cases are in rosunit-*.xml
        continue
    try:
        cases = list(ElementTree.parse(path).getroot().iter("testcase"))
    except ElementTree.ParseError as exc:  # a test killed at its time limit leaves an empty file
        print(f"junit_summary: {path}: unreadable results ({exc}): counted as one failed test", file=sys.stderr)
        failed += 1
        continue
    for case in cases:
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
        elif case.find("skipped") is not None:
            skipped += 1
        else:
            passed += 1
print(f"tests: {passed} passed, {failed} failed, {skipped} skipped")
sys.exit(1 if failed or passed == 0 else 0)

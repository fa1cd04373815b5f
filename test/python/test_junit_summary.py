"""tools/junit_summary.py, the test command's last word: each case counted once, and results a killed test left
unreadable counted as a failure, not a traceback."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "tools" / "junit_summary.py"
CASES = ('<testsuite><testcase name="a"/><testcase name="b"><failure message="x"/></testcase>'
         '<testcase name="c"><skipped/></testcase></testsuite>')


def summarise(results: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), str(results)], capture_output=True, text=True)


def test_each_case_counts_once_and_a_rostest_wrapper_not_at_all(tmp_path):
    (tmp_path / "rosunit-x.xml").write_text('<testsuite><testcase name="a"/><testcase name="b"/></testsuite>')
    (tmp_path / "rostest-x.xml").write_text('<testsuite><testcase name="wrapper"/></testsuite>')
    run = summarise(tmp_path)
    assert (run.returncode, run.stdout.strip()) == (0, "tests: 2 passed, 0 failed, 0 skipped")
    (tmp_path / "pytest.xml").write_text(CASES)
    run = summarise(tmp_path)
    assert (run.returncode, run.stdout.strip()) == (1, "tests: 3 passed, 1 failed, 1 skipped")


def test_an_empty_results_file_is_one_failed_test_with_its_name(tmp_path):
    (tmp_path / "rosunit-x.xml").write_text('<testsuite><testcase name="a"/></testsuite>')
    (tmp_path / "rosunit-killed.xml").write_text("")
    run = summarise(tmp_path)
    assert (run.returncode, run.stdout.strip()) == (1, "tests: 1 passed, 1 failed, 0 skipped")
    assert "rosunit-killed.xml: unreadable results" in run.stderr and "Traceback" not in run.stderr

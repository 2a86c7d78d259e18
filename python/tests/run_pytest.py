"""Runs pytest on one test file for ctest.

pytest exits 5 when it collects no test; a file that runs no test is a
broken test file, so that is a failure here (exit 1), never a pass.
Usage: python3 run_pytest.py TEST_FILE [pytest args...]
"""
import sys

import pytest

if __name__ == "__main__":
    code = pytest.main(["-q", "-p", "no:cacheprovider", *sys.argv[1:]])
    if code == pytest.ExitCode.NO_TESTS_COLLECTED:
        print(f"{sys.argv[1]}: no test collected", file=sys.stderr)
        sys.exit(1)
    sys.exit(int(code))

"""Check that README.md quotes each measured value of its claims table as ``diffobs checks``
prints it: ``python docs/readme_claims.py runs/paper`` (``make reproduce-paper`` runs it
after the checks). Every number in the table's last column must be one of the measured
values the checks print, digit for digit; exit 1 naming those that are not."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NUMBER = re.compile(r"(?<![\w.])[0-9][0-9.]*(?:e-?[0-9]+)?")


def quoted(readme: str) -> list[str]:
    """The numbers of the last column of the claims table (the rows after its header)."""
    table = readme.split("| claim | check | measured |", 1)[1].split("\n\n", 1)[0]
    rows = [line for line in table.splitlines() if line.startswith("|") and "---" not in line]
    return [n for row in rows for n in NUMBER.findall(row.rstrip(" |").rsplit("|", 1)[1])]


# A row of the claims table ends: measured value, the bound with its comparator ("≤ 1e-07")
# or "—", the result.
ROW_END = re.compile(r"(\S+)\s+(?:[≤≥] \S+|—)\s+(?:pass|FAIL)$")


def measured_values(table: str) -> set[str]:
    """The measured values of the rows of ``diffobs checks``'s table."""
    return {m.group(1) for line in table.splitlines()[1:] if (m := ROW_END.search(line))}


def printed(folder: str) -> set[str]:
    """The measured values ``diffobs checks FOLDER`` prints."""
    diffobs = Path(sys.executable).parent / "diffobs"
    out = subprocess.run([str(diffobs), "checks", folder], capture_output=True, text=True).stdout
    return measured_values(out)


def main(folder: str) -> int:
    values = printed(folder)
    wrong = [n for n in quoted((ROOT / "README.md").read_text("utf-8")) if n not in values]
    if wrong:
        print(f"README.md quotes values the checks do not print: {', '.join(wrong)}")
        return 1
    print("README.md quotes the measured values as the checks print them")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

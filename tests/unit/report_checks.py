"""What every report.md must not contain (tests read the report of a run through this)."""

from __future__ import annotations

import re

__all__ = ["overstatements", "report_problems"]

_REPRS = (
    r"\{'[^']*': ",  # a dict
    r"\['[^']*'(, |\])",  # a list of strings
    r"\[-?\d+\.\d+(e-?\d+)?, -?\d+\.\d+",  # a list of floats (an interval [a, b] of integers is text)
    r"\[-?\d+, -?\d+, -?\d+",  # a list of integers
    r"\{-?\d[\d.e+-]*(, -?\d[\d.e+-]*)*\}",  # a set of numbers
    r"np\.(float|int|bool)",
    r"\bNone\b",
    r"\bnan\b",
    r"\bNaN\b",
    r"\binf\b",
    r"array\(",
    r"\bTrue\b",
    r"\bFalse\b",
    r"<[a-zA-Z_.]+ object at 0x",
)
_PLURAL = re.compile(
    r"(?<![\d.e+-])1 (crossings|samples|runs|scenarios|settings|points|joints|conditions|constants|seeds|"
    r"exits|values|figures|recordings|steps|times)\b"
)
_SLIPS = ("grows yes", "grows no", "grows NO", "0 x the band law's", "0.0e+00 m RMS")
# a number printed at full precision (0.0336025 where the rest of the report says 0.0336): six or
# more significant digits after the point; commands in `...` and the versions line are left out
_FULL = re.compile(r"(?<![\w.])(\d+)\.(\d{6,})(?![\w.])")
_OVERSTATED = re.compile(r"\b(reruns?|re-runs?|reproduces)\b", re.IGNORECASE)


def _full_precision(text: str) -> list[str]:
    prose = "\n".join(line for line in text.splitlines() if not line.startswith("Versions:"))
    prose = re.sub(r"`[^`]*`", "", prose)
    out = []
    for m in _FULL.finditer(prose):
        frac = m.group(2).lstrip("0") if int(m.group(1)) == 0 else m.group(2)
        if len(frac) >= 6:
            out.append(f"a number at full precision ({m.group(0)!r})")
    return out


def _cells(row: str) -> int:
    """The cells of a table row: its '|' not escaped as '\\|', less one."""
    return len(re.findall(r"(?<!\\)\|", row)) - 1


def _repeated_limited_rows(table: list[str]) -> list[str]:
    """Rows of a paper-style table (method | loop | limits | ...) whose 'limits on' run has the same
    numbers as its 'limits off' twin: such a row carries nothing and is left out of a report."""
    head = [c.strip() for c in table[0].strip("|").split("|")]
    if head[:3] != ["method", "loop", "limits"]:
        return []
    rows = [[c.strip() for c in r.strip("|").split("|")] for r in table[2:]]
    off = {(r[0], r[1]): r[3:] for r in rows if r[2] == "off"}
    return [f"a limits-on row that repeats its limits-off twin ({' | '.join(r[:3])})" for r in rows
            if r[2] == "on" and off.get((r[0], r[1])) == r[3:]]


def report_problems(text: str) -> list[str]:
    """Python reprs, slips ("1 crossings", "grows yes", an RMS over nothing printed as 0), numbers at
    full precision, duplicated table rows, 'limits on' rows that repeat their 'limits off' twin and
    rows whose cell count differs from their header's, each as a sentence."""
    out = [f"a Python repr ({m.group(0)!r})" for bad in _REPRS for m in [re.search(bad, text)] if m]
    out += [f"a plural after 1 ({m.group(0)!r})" for m in _PLURAL.finditer(text)]
    out += [f"a slip ({s!r})" for s in _SLIPS if s in text]
    out += _full_precision(text)
    table: list[str] = []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            table.append(line)
            continue
        if table:
            rows = table[2:]
            out += [f"a duplicated row ({r!r})" for i, r in enumerate(rows) if r in rows[:i]]
            out += _repeated_limited_rows(table)
            out += [f"a row of {_cells(r)} cells under {_cells(table[0])} ({r!r})" for r in table[1:]
                    if _cells(r) != _cells(table[0])]
        table = []
    return out


def overstatements(text: str) -> list[str]:
    """Words that present the reconstruction as a rerun of the paper ("reruns", "reproduces"), each
    as a sentence; "not a rerun" (the disclaimer itself) and commands in `...` are left out."""
    prose = re.sub(r"`[^`]*`", "", text).replace("not a rerun", "")
    return [f"an overstatement ({m.group(0)!r} in {prose[max(0, m.start() - 40):m.end() + 40]!r})"
            for m in _OVERSTATED.finditer(prose)]

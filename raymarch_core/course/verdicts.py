"""The text of a check, line by line: what `raymarch lesson N --check` prints, and what the
workbook's exercise panel shows, from the same functions (the panel runs them in Pyodide).

Standard library only: nothing here draws, it only says.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..schema import printable


def report_lines(lesson, where: str, report) -> list[str]:
    """The verdicts of a sandbox.Report: a line per function, per case, and the learner's
    own output under the case that printed it."""
    out = [f"lesson {lesson.number}: grading {where}"]
    out += shown(report.loading_output, report.loading_more, "    your file printed while loading")
    for v in report.verdicts:
        out.append(f"  {v.exercise.name:<16} {'ok' if v.passed else 'FAILED'}"
                   + ("" if v.summary in ("ok", "FAILED") else f": {v.summary}"))
        for line in v.lines:
            out.append(f"      {'ok    ' if line.passed else 'FAILED'}  {line.text}")
            out += shown(line.output, line.more_output, "              it printed")
        if v.diagnosis:
            out.append(f"    diagnosis: {v.diagnosis}")
        if v.hint:
            out.append(f"    hint: {v.hint}")
        if v.note:
            out.append(f"    note: {v.note}")
    out += shown(report.stray, report.stray_more, "    written past print, straight to the terminal's file descriptors")
    return out


def picture_lines(report, size: tuple[int, int], over: int, why: str, crashed: Iterable[str], where: str) -> list[str]:
    """What the check picture shows: ``over`` pixels differ by more than 1/255 (-1: the
    learner's picture was not drawn, ``why``); ``where`` names the picture's file, or the page."""
    w, h = size
    out = [f"  picture: {where} (above: the reference | yours; below: the difference | the steps)"]
    out += shown(report.picture_output, report.picture_more, "    your functions printed while drawing")
    if over < 0:
        out.append(f"    yours: none: {why}")
    elif over == 0:
        out.append(f"    every one of the {w * h} pixels agrees with the reference's to 1/255")
    else:
        out.append(f"    {over} of {w * h} pixels differ by more than 1/255 (black in the difference: equal; red to "
                   "yellow: 1/255 to 2/255 and more; magenta: one hits where the other misses)")
    crashed = sorted(crashed)
    if crashed:
        out.append(f"    left out of the picture: your {', '.join(crashed)} (it failed above; the project's takes its "
                   "place)")
    drawn = "drawn" if over >= 0 else "to be drawn"
    if report.yours:
        out.append(f"    {drawn} with your {', '.join(report.yours)}"
                   + (f"; the project's {', '.join(report.project)}" if report.project else ""))
    else:
        out.append(f"    {drawn} with the project's {', '.join(report.project)} only: each function you write takes "
                   "its place")
    return out


def summary_line(report, picture_ok: bool) -> str:
    passed = sum(v.passed for v in report.verdicts)
    return (f"{passed} of {len(report.verdicts)} functions passed"
            + ("" if picture_ok else "; your picture is not the reference's yet"))


def all_passed(report, picture_ok: bool) -> bool:
    return all(v.passed for v in report.verdicts) and picture_ok


def shown(lines, more: int, heading: str) -> list[str]:
    """The learner's own output, marked off from the verdict lines by "| "."""
    if not lines and not more:
        return []
    count = f"{len(lines)} lines and more, until it was stopped" if more < 0 else \
        f"{len(lines) + more} line{'s' if len(lines) + more != 1 else ''}"
    indent = " " * (len(heading) - len(heading.lstrip()) + 2)
    out = [f"{heading} ({count}):"]
    out += [f"{indent}| {printable(text)}" for text in lines]
    if more:
        out.append(f"{indent}({'more lines' if more < 0 else f'{more} more line' + 's' * (more != 1)} not shown)")
    return out


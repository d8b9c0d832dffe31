"""Render tables (lists of dicts) as Markdown for reports."""

from __future__ import annotations

from collections.abc import Sequence


def format_value(value: object, floatfmt: str = ".3g") -> str:
    """One cell: None -> '-', floats with `floatfmt`, everything else with str()."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        return format(value, floatfmt)
    return str(value)


def markdown_table(
    rows: Sequence[dict[str, object]], columns: Sequence[str] | None = None, floatfmt: str = ".3g"
) -> str:
    """A GitHub-style Markdown table; columns default to the keys in first-seen order."""
    if columns is None:
        seen: dict[str, None] = {}
        for row in rows:
            seen.update(dict.fromkeys(row))
        columns = list(seen)
    lines = ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(format_value(row.get(c), floatfmt) for c in columns) + " |")
    return "\n".join(lines) + "\n"

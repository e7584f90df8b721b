"""Reports people read: an HTML page of tables and figures, and the same tables in a terminal.

    >>> report = HtmlReport("Scenario 2")
    >>> report.table([{"policy": "keep-right", "turn": "right"}], caption="T-junction")
    >>> report.figure("run.png", "keep-right weights in corridor-floor")
    >>> report.write("out/report.html")

Figures are referenced by path relative to the report, so the folder can be moved as a whole.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from repertoire.files import provenance, write_text

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 70em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; } td:first-child, th:first-child { text-align: left; }
figure { display: inline-block; margin: 0.5em; vertical-align: top; }
figure img { max-width: 34em; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; max-width: 34em; }
footer { margin-top: 3em; font-size: 0.8em; color: #777; }
"""


def cell(value: Any) -> str:
    """A table cell as text: floats rounded to 3 significant decimals, None as a dash."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3f}"
    return str(value)


def columns_of(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Every key of the rows, in order of first appearance: rows of one table may differ."""
    return list(dict.fromkeys(key for row in rows for key in row))


def text_table(rows: Sequence[Mapping[str, Any]], title: str | None = None) -> str:
    """Rows of dicts as an aligned plain-text table (a column for every key of any row)."""
    if not rows:
        return f"{title}\n(no rows)" if title else "(no rows)"
    columns = columns_of(rows)
    body = [[cell(row.get(c)) for c in columns] for row in rows]
    widths = [max(len(c), *(len(r[i]) for r in body)) for i, c in enumerate(columns)]
    lines = [title] if title else []
    lines.append("  ".join(c.ljust(w) for c, w in zip(columns, widths, strict=True)))
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)) for r in body]
    return "\n".join(lines)


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Rows of dicts as a GitHub-flavoured Markdown table, for READMEs."""
    if not rows:
        return ""
    columns = columns_of(rows)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(row.get(c)) for c in columns) + " |" for row in rows]
    return "\n".join(lines)


class HtmlReport:
    """An HTML page built section by section and written atomically."""

    def __init__(self, title: str) -> None:
        self.title = title
        self._parts: list[str | tuple[Path, str] | tuple[str, Path, str]] = [
            f"<h1>{html.escape(title)}</h1>"
        ]

    def heading(self, text: str, level: int = 2) -> None:
        """Start a section."""
        self._parts.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def paragraph(self, text: str) -> None:
        """A paragraph of plain text."""
        self._parts.append(f"<p>{html.escape(text)}</p>")

    def table(self, rows: Sequence[Mapping[str, Any]], caption: str | None = None) -> None:
        """A table of rows of dicts (a column for every key of any row)."""
        if not rows:
            self._parts.append("<p>(no rows)</p>")
            return
        columns = columns_of(rows)
        head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(cell(r.get(c)))}</td>" for c in columns) + "</tr>"
            for r in rows
        )
        cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        self._parts.append(
            f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
        )

    def link(self, path: str | os.PathLike[str], text: str) -> None:
        """A paragraph linking another file (such as a sub-report), relative to the page."""
        self._parts.append(("link", Path(path), text))

    def figure(self, path: str | os.PathLike[str], caption: str) -> None:
        """An image with a caption; consecutive figures sit side by side."""
        self._parts.append((Path(path), caption))

    def render(self, base: Path) -> str:
        """The page as HTML, with figure paths relative to ``base``."""
        body = []
        for part in self._parts:
            if isinstance(part, tuple) and len(part) == 3:
                _, target, text = part
                href = os.path.relpath(target, base)
                body.append(f'<p><a href="{html.escape(href)}">{html.escape(text)}</a></p>')
            elif isinstance(part, tuple):
                path, caption = part
                src = os.path.relpath(path, base)
                body.append(
                    f'<figure><img src="{html.escape(src)}" alt="{html.escape(caption)}">'
                    f"<figcaption>{html.escape(caption)}</figcaption></figure>"
                )
            else:
                body.append(part)
        made = provenance()
        footer = (
            f"<footer>{html.escape(made['software'])} &middot; "
            f"<code>{html.escape(made['command'])}</code></footer>"
        )
        return (
            f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head>"
            f"<body>{''.join(body)}{footer}</body></html>\n"
        )

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write the page atomically."""
        path = Path(path)
        write_text(path, self.render(path.parent))
        return path

"""A small document model rendered to Markdown and to self-contained-folder HTML."""

from __future__ import annotations

import html
import os
import re
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Doc:
    root: Path  # the report folder; image paths are written relative to it
    blocks: list = field(default_factory=list)

    def h(self, level: int, text: str):
        self.blocks.append(("h", level, text))

    def p(self, text: str):
        self.blocks.append(("p", text))

    def note(self, text: str):
        self.blocks.append(("note", text))

    def bullets(self, items):
        self.blocks.append(("ul", list(items)))

    def figures(self, items):
        """items: [(png path, caption)]; shown two per row."""
        items = [(Path(p), c) for p, c in items if p is not None]
        if items:
            self.blocks.append(("figs", items))

    def table(self, headers, rows, caption: str = ""):
        self.blocks.append(("table", list(headers), [list(map(str, r)) for r in rows], caption))

    # ------------------------------------------------------------------ render
    def _rel(self, path: Path) -> str:
        return Path(os.path.relpath(path, self.root)).as_posix()

    def _pdf(self, path: Path) -> str | None:
        """The relative path of the figure's PDF, None where none was written (the
        pictures of ``acts-hough show`` are PNG only, a report can be too)."""
        pdf = path.with_suffix(".pdf")
        return self._rel(pdf) if pdf.is_file() else None

    def markdown(self) -> str:
        out = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2])
            elif kind == "p":
                out.append(b[1])
            elif kind == "note":
                out.append("> **Note.** " + b[1])
            elif kind == "ul":
                out.append("\n".join(f"- {x}" for x in b[1]))
            elif kind == "figs":
                lines = []
                for path, cap in b[1]:
                    rel = self._rel(path)
                    pdf = self._pdf(path)
                    lines.append(f"![{cap}]({rel})\n*{cap}*" + (f" ([PDF]({pdf}))" if pdf else ""))
                out.append("\n\n".join(lines))
            elif kind == "table":
                headers, rows, cap = b[1], b[2], b[3]
                t = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
                t += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in rows]
                if cap:
                    t.insert(0, f"*{cap}*\n")
                out.append("\n".join(t))
        return "\n\n".join(out) + "\n"

    def html(self, title: str) -> str:
        body = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                body.append(f"<h{b[1]}>{_inline(b[2])}</h{b[1]}>")
            elif kind == "p":
                body.append(f"<p>{_inline(b[1])}</p>")
            elif kind == "note":
                body.append(f'<p class="note"><b>Note.</b> {_inline(b[1])}</p>')
            elif kind == "ul":
                body.append("<ul>" + "".join(f"<li>{_inline(x)}</li>" for x in b[1]) + "</ul>")
            elif kind == "figs":
                cells = []
                for path, cap in b[1]:
                    rel = html.escape(self._rel(path))
                    pdf = self._pdf(path)
                    link = f' (<a href="{html.escape(pdf)}">PDF</a>)' if pdf else ""
                    cells.append(
                        f'<figure><a href="{rel}"><img src="{rel}" alt="{html.escape(cap)}"></a>'
                        f'<figcaption>{_inline(cap)}{link}</figcaption></figure>'
                    )
                body.append('<div class="figs">' + "".join(cells) + "</div>")
            elif kind == "table":
                headers, rows, cap = b[1], b[2], b[3]
                t = ["<table>"]
                if cap:
                    t.append(f"<caption>{_inline(cap)}</caption>")
                t.append("<tr>" + "".join(f"<th>{_inline(h)}</th>" for h in headers) + "</tr>")
                for r in rows:
                    t.append("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>")
                t.append("</table>")
                body.append("\n".join(t))
        return _HTML.format(title=html.escape(title), body="\n".join(body))


def _inline(text: str) -> str:
    """Escape, then the Markdown inline bits used here: **bold**, *italic*, `code`, [a](b)."""
    s = html.escape(str(text), quote=False)
    s = re.sub(r"`([^`]+)`", r"<code>\1</code>", s)
    s = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", s)
    s = re.sub(r"(?<![\w*])\*([^*\s][^*]*)\*(?![\w*])", r"<i>\1</i>", s)
    s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', s)
    return s


_HTML = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; max-width: 1200px;
       margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.45; }}
h1 {{ border-bottom: 2px solid #444; }} h2 {{ border-bottom: 1px solid #bbb; margin-top: 2em; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }}
th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }}
th {{ background: #eee; }} td:first-child, th:first-child {{ text-align: left; }}
caption {{ caption-side: top; text-align: left; font-style: italic; padding: 0.3em 0; }}
.figs {{ display: grid; grid-template-columns: 1fr 1fr; gap: 1em; }}
figure {{ margin: 0; }} figure img {{ width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.9em; color: #444; }}
.note {{ background: #fff6d6; border-left: 4px solid #e0b000; padding: 0.4em 0.8em; }}
code {{ background: #f3f3f3; padding: 0 0.2em; }}
</style></head><body>
{body}
</body></html>
"""

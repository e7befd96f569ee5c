"""The index as a list of blocks, rendered twice: index.md (for the repository and reviewers)
and index.html (which shows the figures inline). One structure, so the two never disagree."""
import html
from dataclasses import dataclass, field

from . import formatting, tables


@dataclass
class Heading:
    text: str
    level: int = 2
    anchor: str = ""


@dataclass
class Paragraph:
    text: str


@dataclass
class Bullets:
    items: list


@dataclass
class TableBlock:
    table: object
    files: dict = field(default_factory=dict)   # ext -> path relative to the index


@dataclass
class FigureBlock:
    title: str
    png: str          # relative path
    others: list      # other renderings, relative paths
    notes: list


def _link(path):
    return f"[{path.rsplit('.', 1)[-1].upper()}]({path})"


def markdown(blocks):
    out = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append(f"{'#' * b.level} {b.text}")
        elif isinstance(b, Paragraph):
            out.append(b.text)
        elif isinstance(b, Bullets):
            out.append("\n".join(f"- {formatting.markdown_escape(i)}" for i in b.items)
                       if b.items else "- (none)")
        elif isinstance(b, TableBlock):
            text = tables.markdown(b.table, heading_level=4)
            if b.files:
                text += "\nFiles: " + " · ".join(_link(p) for p in b.files.values()) + "\n"
            out.append(text.rstrip("\n"))
        elif isinstance(b, FigureBlock):
            parts = [f"#### {b.title}", "", f"![{b.title}]({b.png})", "",
                     "Files: " + " · ".join(_link(p) for p in [b.png] + b.others)]
            if b.notes:
                parts += [""] + [f"- {formatting.markdown_escape(n)}" for n in b.notes]
            out.append("\n".join(parts))
        out.append("")
    return "\n".join(out)


STYLE = """
body { font-family: sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; }
th { background: #f0f0f0; } td.num { text-align: right; white-space: nowrap; }
img { max-width: 100%; border: 1px solid #eee; } ul.notes { font-size: 0.85em; color: #444; }
"""


def html_page(title, blocks):
    esc = html.escape
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{esc(title)}</title><style>{STYLE}</style></head><body>"]
    for b in blocks:
        if isinstance(b, Heading):
            anchor = f' id="{esc(b.anchor)}"' if b.anchor else ""
            out.append(f"<h{b.level}{anchor}>{esc(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            out.append(f"<p>{esc(b.text)}</p>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{esc(i)}</li>" for i in b.items or ["(none)"])
                       + "</ul>")
        elif isinstance(b, TableBlock):
            out.append(f"<h4>{esc(b.table.title)}</h4>")
            out.append(tables.html(b.table))
            if b.files:
                out.append("<p>Files: " + " · ".join(
                    f'<a href="{esc(p)}">{esc(p.rsplit(".", 1)[-1].upper())}</a>'
                    for p in b.files.values()) + "</p>")
        elif isinstance(b, FigureBlock):
            out.append(f"<h4>{esc(b.title)}</h4>")
            out.append(f'<a href="{esc(b.png)}"><img src="{esc(b.png)}" alt="{esc(b.title)}"></a>')
            out.append("<p>Files: " + " · ".join(
                f'<a href="{esc(p)}">{esc(p.rsplit(".", 1)[-1].upper())}</a>'
                for p in [b.png] + b.others) + "</p>")
            if b.notes:
                out.append('<ul class="notes">' + "".join(f"<li>{esc(n)}</li>" for n in b.notes)
                           + "</ul>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"

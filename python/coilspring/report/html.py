"""A small, dependency-free HTML page builder for the report (plots embedded as base64 PNG)."""
from __future__ import annotations

import base64
import html

STYLE = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
.table-wrap { max-width: 100%; overflow-x: auto; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; } td:first-child, th:first-child { text-align: left; }
.note { color: #555; font-size: 0.9em; } .problem { color: #a00; }
.unavailable { color: #888; font-style: italic; }
img { max-width: 100%; }
"""


class Page:
    def __init__(self, title: str):
        self.title = title
        self.parts = []

    def h(self, level: int, text: str):
        self.parts.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def p(self, text: str, cls: str = ""):
        attr = f' class="{cls}"' if cls else ""
        self.parts.append(f"<p{attr}>{html.escape(text)}</p>")

    def raw(self, markup: str):
        self.parts.append(markup)

    def table(self, header, rows, data_file: str = ""):
        head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
        # thead/tbody for screen readers and copy-paste; a wide table scrolls inside its own box
        # instead of widening the page (checked in a browser at 800 px: tests/test_report_browser.py).
        self.parts.append(f'<div class="table-wrap"><table><thead><tr>{head}</tr></thead>'
                          f"<tbody>{body}</tbody></table></div>")
        if data_file:
            self.data_link(data_file)

    def image(self, png: bytes, alt: str, data_file: str = ""):
        data = base64.b64encode(png).decode("ascii")
        self.parts.append(f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">')
        if data_file:
            self.data_link(data_file)

    def data_link(self, data_file: str):
        self.parts.append(f'<p class="note">data: <a href="{html.escape(data_file)}">{html.escape(data_file)}</a></p>')

    def render(self) -> str:
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
                f"<title>{html.escape(self.title)}</title><style>{STYLE}</style></head><body>\n"
                + "\n".join(self.parts) + "\n</body></html>\n")

"""Report blocks rendered to Markdown and to a self-contained HTML page (figures inlined)."""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Section:
    """One experiment's part of the report: a title, blocks, CSV tables and timings."""

    name: str
    title: str
    blocks: list = field(default_factory=list)
    seconds: float = 0.0
    runs_computed: int = 0
    runs_total: int = 0
    #: why the verdicts only indicate (a quick budget, fewer runs than the paper's 30), or "" when they decide
    indicative: str = ""

    def text(self, s: str) -> None:
        self.blocks.append(("p", s))

    def table(self, header: list[str], rows: list[list], caption: str = "") -> None:
        self.blocks.append(("table", header, rows, caption))

    def figure(self, filename: str, caption: str) -> None:
        self.blocks.append(("img", filename, caption))

    def verdict(self, claim: str, outcome: str, numbers: str) -> None:
        """A claim of the paper and whether it held (``reproduced``, ``not reproduced``, ``mixed``); under a
        budget too small to decide, the outcome is only indicated and never reads "reproduced"."""
        if self.indicative:
            said = {"reproduced": "holds", "not reproduced": "does not hold"}.get(outcome, outcome)
            outcome = f"indicative ({self.indicative}): {said}"
        self.blocks.append(("verdict", claim, outcome, numbers))


def fmt(v) -> str:
    if isinstance(v, str):
        return v
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e4 or abs(v) < 1e-3:
        return f"{v:.4e}"
    return f"{v:.4f}" if abs(v) < 10 else f"{v:.2f}"


def to_markdown(sections: list[Section], header: str) -> str:
    out = [header]
    for s in sections:
        out.append(f"\n## {s.title}\n")
        out.append(f"_{s.runs_total} runs ({s.runs_computed} computed in this invocation), {s.seconds:.1f} s._\n")
        for b in s.blocks:
            if b[0] == "p":
                out.append(b[1] + "\n")
            elif b[0] == "table":
                _, head, rows, caption = b
                if caption:
                    out.append(f"**{caption}**\n")
                out.append("| " + " | ".join(head) + " |")
                out.append("|" + "---|" * len(head))
                out.extend("| " + " | ".join(fmt(c) for c in r) + " |" for r in rows)
                out.append("")
            elif b[0] == "img":
                out.append(f"\n![{b[2]}]({b[1]})\n\n_{b[2]}_\n")
            elif b[0] == "verdict":
                out.append(f"- **{b[2].upper()}** — {b[1]}: {b[3]}")
        out.append("")
    return "\n".join(out) + "\n"


def to_html(sections: list[Section], title: str, intro: str, out_dir: Path) -> str:
    css = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
           "table{border-collapse:collapse;margin:.6em 0;font-size:13px}td,th{border:1px solid #bbb;padding:3px 7px;"
           "text-align:right}th{background:#eee}td:first-child,th:first-child{text-align:left}"
           "img{max-width:100%}.v{margin:.3em 0}.reproduced{color:#070}.not{color:#a00}.mixed{color:#a60}.indicative{color:#555}")
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
             f"<style>{css}</style></head><body><h1>{html.escape(title)}</h1><p>{html.escape(intro)}</p>"]
    for s in sections:
        parts.append(f"<h2>{html.escape(s.title)}</h2><p><i>{s.runs_total} runs ({s.runs_computed} computed in this "
                     f"invocation), {s.seconds:.1f} s.</i></p>")
        for b in s.blocks:
            if b[0] == "p":
                parts.append(f"<p>{html.escape(b[1])}</p>")
            elif b[0] == "table":
                _, head, rows, caption = b
                cap = f"<caption><b>{html.escape(caption)}</b></caption>" if caption else ""
                parts.append(f"<table>{cap}<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"
                             + "".join("<tr>" + "".join(f"<td>{html.escape(fmt(c))}</td>" for c in r) + "</tr>"
                                       for r in rows) + "</table>")
            elif b[0] == "img":
                data = base64.b64encode((out_dir / b[1]).read_bytes()).decode()
                parts.append(f"<figure><img src='data:image/png;base64,{data}' alt='{html.escape(b[2])}'>"
                             f"<figcaption>{html.escape(b[2])}</figcaption></figure>")
            elif b[0] == "verdict":
                cls = {"reproduced": "reproduced", "not reproduced": "not", "mixed": "mixed"}.get(b[2], "indicative")
                parts.append(f"<div class='v'><b class='{cls}'>{html.escape(b[2].upper())}</b> — "
                             f"{html.escape(b[1])}: {html.escape(b[3])}</div>")
    parts.append("</body></html>\n")
    return "".join(parts)

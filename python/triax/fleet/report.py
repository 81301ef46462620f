"""RESULTS/fleet.html: one self-contained page with each parameter's spread over the fleet, the
outliers marked and linked to their unit's report, the failures with their reasons, the yield."""
from __future__ import annotations

import datetime
import html
import json
import math
import os
from typing import Any, Optional

from .records import write_atomically
from .table import PARAMETERS


def _read_results(results: str) -> tuple[dict, list[dict[str, Any]]]:
    import pandas

    summary_path = os.path.join(results, "fleet.json")
    table_path = os.path.join(results, "fleet.csv")
    for p in (summary_path, table_path):
        if not os.path.isfile(p):
            raise ValueError(f"{p}: not found (RESULTS is the folder `python3 -m triax.fleet calibrate -o` wrote)")
    with open(summary_path, encoding="utf-8") as f:
        summary = json.load(f)
    frame = pandas.read_csv(table_path, keep_default_na=False, na_values=[""], float_precision="round_trip")
    rows = []
    for r in frame.to_dict("records"):
        rows.append({k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()})
    return summary, rows


def _unit_report(results: str, row: dict[str, Any], sensor: str, page_dir: str) -> Optional[str]:
    """The unit's own `triax report` beside its CAL.json (made once), as a link from the page."""
    import triax

    units = os.path.join(results, "units")
    target = os.path.join(units, f"{row['unit']}.html")
    cal = os.path.join(units, f"{row['unit']}.json")
    if not os.path.isfile(target) and sensor != "thermal" and os.path.isfile(cal):
        args = ["report", row["input"], cal, "-o", target] + (["--imu"] if sensor == "imu" else [])
        status, _, _ = triax.run_command(args)
        if status != 0:
            target = cal
    elif not os.path.isfile(target):
        target = cal
    return os.path.relpath(target, page_dir) if os.path.isfile(target) else None


def report(results: str, output: Optional[str] = None) -> str:
    """Writes the fleet's page (default RESULTS/fleet.html) and returns its path."""
    from .. import _triax

    if not hasattr(_triax, "report_assets"):
        raise ValueError("this triax was built without the report (TRIAX_BUILD_REPORT=OFF): no fleet page")
    summary, rows = _read_results(results)
    output = output or os.path.join(results, "fleet.html")
    page_dir = os.path.dirname(os.path.abspath(output))
    for r in rows:
        r["outlier"] = bool(r["outlier"]) if not isinstance(r["outlier"], str) else r["outlier"] == "True"
        if r["outlier"]:
            r["report"] = _unit_report(results, r, summary["sensor"], page_dir)
        elif r["status"] == "failed":
            record = os.path.join(results, "units", f"{r['unit']}.record.json")
            r["report"] = os.path.relpath(record, page_dir) if os.path.isfile(record) else None
    figures = []
    for sensor, per in summary["statistics"].items():
        for p in PARAMETERS:
            s = per.get(p)
            if s and s["spread"] > 0:
                figures.append({"sensor": sensor, "parameter": p, **s})
    data = {"results": os.path.abspath(results), "summary": summary, "rows": rows, "figures": figures,
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    assets = _triax.report_assets()
    with open(os.path.join(os.path.dirname(__file__), "fleet.js"), encoding="utf-8") as f:
        script = f.read()
    counts = summary["counts"]
    page = "\n".join([
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>triax fleet: {html.escape(os.path.basename(os.path.abspath(results)))}</title>",
        "<style>", assets["uplot_css"], assets["report_css"],
        "td.l, th.l { text-align: left; } tr.outlier td { background: #fdecec; }", "</style>", "</head>", "<body>",
        "<header><h1>triax fleet report</h1>",
        f'<div class="meta">{html.escape(data["results"])} &middot; {counts["units"]} units, '
        f'{html.escape(summary["sensor"])} &middot; triax {html.escape(summary["triax_version"])} with '
        f'<code>{html.escape(" ".join(summary["flags"]) or "default flags")}</code> &middot; outliers beyond robust '
        f'z {summary["outlier_z"]:g} &middot; plots: uPlot {html.escape(assets["uplot_version"])} (MIT)</div></header>',
        '<section><h2>Yield</h2><div id="yield"></div></section>',
        '<section><h2>Outliers</h2><div id="outliers"></div></section>',
        '<section><h2>Failures</h2><div id="failures"></div></section>',
        '<h2 class="figures-title">Each parameter over the fleet</h2>', '<div id="figures"></div>',
        '<script id="triax-data" type="application/json">' + json.dumps(data).replace("</", "<\\/") + "</script>",
        "<script>", assets["uplot_js"], "</script>", "<script>", script, "</script>", "</body>", "</html>", ""])
    write_atomically(output, page)
    return output

// The fleet page's tables and figures, drawn from the JSON that triax.fleet.report embeds. Each
// parameter is a strip of the units' values (unit by unit, in name order) with the fleet's
// median and the outlier limits; outliers in red. Every figure registers in window.triaxFigures
// with its axis titles and outliers, so the browser test can check what was drawn.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("triax-data").textContent);
  const figures = (window.triaxFigures = {});
  const z = data.summary.outlier_z;

  function el(tag, attrs, parent, text) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function table(parent, header, rows) {
    const t = el("table", {}, parent);
    const h = el("tr", {}, t);
    header.forEach((c) => el("th", { class: "l" }, h, c));
    rows.forEach((r) => {
      const tr = el("tr", r.outlier ? { class: "outlier" } : {}, t);
      r.cells.forEach((c) => {
        const td = el("td", { class: "l" }, tr);
        if (c && c.href) el("a", { href: c.href }, td, c.text);
        else td.textContent = c == null ? "" : String(c);
      });
    });
    return t;
  }

  const c = data.summary.counts;
  const yieldPct = c.units ? (100 * (c.ok + c.warn)) / c.units : 0;
  const status = el("div", { class: "status " + (c.failed ? "fail" : c.warn || c.outliers ? "warn" : "pass") },
                    document.getElementById("yield"));
  el("strong", {}, status, `yield ${yieldPct.toFixed(1)} %`);
  status.appendChild(document.createTextNode(
      `: ${c.units} units, ${c.ok} ok, ${c.warn} with warnings, ${c.failed} failed, ${c.outliers} outliers`));

  const link = (r) => (r.report ? { href: r.report, text: r.unit } : r.unit);
  const outliers = data.rows.filter((r) => r.outlier);
  if (outliers.length) {
    table(document.getElementById("outliers"), ["unit", "sensor", "why"],
          outliers.map((r) => ({ outlier: true, cells: [link(r), r.sensor, r.outlier_reason] })));
  } else {
    el("p", {}, document.getElementById("outliers"), `No unit lies beyond a robust z of ${z}.`);
  }
  const failed = data.rows.filter((r) => r.status === "failed");
  if (failed.length) {
    table(document.getElementById("failures"), ["unit", "sensor", "reason"],
          failed.map((r) => ({ cells: [link(r), r.sensor, r.reason] })));
  } else {
    el("p", {}, document.getElementById("failures"), "Every unit was calibrated.");
  }

  const width = () => Math.min(1100, document.body.clientWidth - 40);
  for (const f of data.figures) {
    const rows = data.rows.filter((r) => r.sensor === f.sensor && r.status !== "failed" && r[f.parameter] != null);
    const id = `${f.sensor}-${f.parameter}`;
    const xLabel = "unit (in name order)";
    const yLabel = `${f.parameter} (${f.sensor})`;
    const fig = el("figure", { class: "fig", id: id, "data-fig": id }, document.getElementById("figures"));
    el("figcaption", {}, fig,
       `${f.sensor} ${f.parameter}: median ${f.median.toPrecision(6)}, robust spread ${f.spread.toPrecision(3)} over ` +
       `${f.units} units`);
    const x = rows.map((_, k) => k);
    const values = rows.map((r) => r[f.parameter]);
    const flagged = rows.map((r) => (r.outlier && r.outlier_reason.includes(f.parameter + " z") ? r[f.parameter] : null));
    const level = (v) => x.map(() => v);
    const plot = new uPlot(
      {
        width: width(), height: 220,
        scales: { x: { time: false, range: () => [-0.5, rows.length - 0.5] } },
        axes: [{ label: xLabel, values: (u, s) => s.map((v) => (rows[v] ? rows[v].unit : "")) }, { label: yLabel, size: 80 }],
        series: [
          { label: "unit", value: (u, v) => (rows[v] ? rows[v].unit : "") },
          { label: "value", stroke: "#1f77b4", paths: () => null, points: { show: true, size: 5, fill: "#1f77b4" } },
          { label: "outlier", stroke: "#d62728", paths: () => null, points: { show: true, size: 10, fill: "#d62728" } },
          { label: "median", stroke: "#2ca02c", width: 1, points: { show: false } },
          { label: `median - ${z} spread`, stroke: "#ff7f0e", width: 1, dash: [5, 5], points: { show: false } },
          { label: `median + ${z} spread`, stroke: "#ff7f0e", width: 1, dash: [5, 5], points: { show: false } },
        ],
      },
      [x, values, flagged, level(f.median), level(f.median - z * f.spread), level(f.median + z * f.spread)],
      fig);
    figures[id] = { title: fig.querySelector("figcaption").textContent, axes: [xLabel, yLabel], element: fig, plot,
                    outliers: rows.filter((r, k) => flagged[k] != null).map((r) => r.unit) };
  }
  window.triaxReady = true;
})();

// The calibration report's figures, drawn from the JSON that `triax report` embeds.
// 2-D plots with uPlot (canvas, fast for 10^5 points); the 3-D clouds and the coverage map
// on plain canvases. Every figure registers itself in window.triaxFigures with its axis
// titles, so the browser test can check what was drawn. With "#only=ID" in the address
// only that figure is shown (how `--png` photographs each one).
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("triax-data").textContent);
  const figures = (window.triaxFigures = {});
  const only = (location.hash.match(/only=([\w-]+)/) || [])[1];
  const colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f",
                   "#bcbd22", "#17becf"];

  function el(tag, attrs, parent, text) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  // A <figure> for one plot, skipped when another is asked for alone.
  function figure(id, title, axes) {
    if (only && only !== id) return null;
    const f = el("figure", { class: "fig", id: id, "data-fig": id }, document.getElementById("figures"));
    el("figcaption", {}, f, title);
    figures[id] = { title: title, axes: axes, element: f };
    return f;
  }

  function width() {
    return only ? 1100 : Math.min(1100, document.body.clientWidth - 40);
  }

  // A log axis's tick labels: plain numbers from 10^-3 to 10^4, powers of ten beyond.
  function logTickLabels(u, splits) {
    return splits.map((v) => {
      if (v == null) return "";
      if (v === 0) return "0";
      const a = Math.abs(v);
      if (a >= 1e-3 && a < 1e4) return String(+v.toPrecision(3));
      const [m, e] = v.toExponential(2).split("e");
      const mantissa = String(+m);
      return (mantissa === "1" ? "" : mantissa + "\u00d7") + "1e" + String(+e);
    });
  }

  function linePlot(id, title, xLabel, yLabel, x, series, opts) {
    const f = figure(id, title, [xLabel, yLabel]);
    if (!f) return;
    opts = opts || {};
    const u = new uPlot(
      {
        width: width(),
        height: 360,
        scales: {
          x: { time: false, distr: opts.log ? 3 : 1 },
          // Counts start at zero, so that a thin sector looks thin.
          y: opts.fromZero ? { range: (u, lo, hi) => [0, Math.max(1, hi) * 1.1] } : { distr: opts.log ? 3 : 1 },
        },
        // uPlot's own labels round a log axis's ticks below 10^-3 to "0".
        axes: opts.log
          ? [{ label: xLabel, values: logTickLabels }, { label: yLabel, size: 70, values: logTickLabels }]
          : [{ label: xLabel }, { label: yLabel, size: 70 }],
        series: [{ label: xLabel }].concat(
          series.map((s, k) => {
            const colour = s.colour || colours[k % colours.length];
            const line = { label: s.label, stroke: colour, width: 1, dash: s.dash, points: { show: false } };
            // Scatter: points only, no joining line.
            return s.points ? Object.assign(line, { paths: () => null, points: { show: true, size: 3, fill: colour } }) : line;
          })
        ),
        hooks: opts.hooks || {},
        cursor: opts.cursor || {},
      },
      [x].concat(series.map((s) => s.values)),
      f
    );
    figures[id].plot = u;
  }

  // Orthographic 3-D scatter, turned by dragging; a wireframe sphere of `radius` if given.
  function cloud(id, title, points, unit, radius, centre) {
    const axes = ["x (" + unit + ")", "y (" + unit + ")", "z (" + unit + ")"];
    const f = figure(id, title, axes);
    if (!f) return;
    const size = only ? 700 : 460;
    const canvas = el("canvas", { width: size, height: size, class: "cloud" }, f);
    el("div", { class: "axis-titles" }, f, "axes: " + axes.join(", ") + " · drag to turn");
    const [xs, ys, zs] = points;
    const c = centre || [0, 0, 0];
    let extent = radius || 0;
    for (let i = 0; i < xs.length; i++) {
      extent = Math.max(extent, Math.hypot(xs[i] - c[0], ys[i] - c[1], zs[i] - c[2]));
    }
    let yaw = 0.6, pitch = 0.4;
    const ctx = canvas.getContext("2d");
    function project(x, y, z) {
      const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
      const x1 = cy * x - sy * y, y1 = sy * x + cy * y;
      const z2 = cp * z - sp * y1;
      const s = (0.45 * size) / extent;
      return [size / 2 + s * x1, size / 2 - s * z2];
    }
    function draw() {
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, size, size);
      if (radius) {
        ctx.strokeStyle = "rgba(0,0,0,0.18)";
        for (let k = -2; k <= 2; k++) {
          const lat = (k * Math.PI) / 6;
          ctx.beginPath();
          for (let a = 0; a <= 64; a++) {
            const lon = (a / 64) * 2 * Math.PI;
            const p = project(radius * Math.cos(lat) * Math.cos(lon), radius * Math.cos(lat) * Math.sin(lon), radius * Math.sin(lat));
            a ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1]);
          }
          ctx.stroke();
        }
        for (let k = 0; k < 6; k++) {
          const lon = (k * Math.PI) / 6;
          ctx.beginPath();
          for (let a = 0; a <= 64; a++) {
            const lat = (a / 64) * 2 * Math.PI;
            const p = project(radius * Math.cos(lat) * Math.cos(lon), radius * Math.cos(lat) * Math.sin(lon), radius * Math.sin(lat));
            a ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1]);
          }
          ctx.stroke();
        }
      }
      ctx.fillStyle = "rgba(31,119,180,0.55)";
      for (let i = 0; i < xs.length; i++) {
        const p = project(xs[i] - c[0], ys[i] - c[1], zs[i] - c[2]);
        ctx.fillRect(p[0] - 1, p[1] - 1, 2, 2);
      }
      ["x", "y", "z"].forEach((name, k) => {
        const v = [0, 0, 0];
        v[k] = extent * 1.05;
        const o = project(0, 0, 0), p = project(v[0], v[1], v[2]);
        ctx.strokeStyle = colours[k + 1];
        ctx.beginPath();
        ctx.moveTo(o[0], o[1]);
        ctx.lineTo(p[0], p[1]);
        ctx.stroke();
        ctx.fillStyle = colours[k + 1];
        ctx.fillText(axes[k], p[0] + 3, p[1] - 3);
      });
    }
    let drag = null;
    canvas.addEventListener("mousedown", (e) => (drag = [e.clientX, e.clientY]));
    window.addEventListener("mouseup", () => (drag = null));
    canvas.addEventListener("mousemove", (e) => {
      if (!drag) return;
      yaw += (e.clientX - drag[0]) * 0.01;
      pitch += (e.clientY - drag[1]) * 0.01;
      drag = [e.clientX, e.clientY];
      draw();
    });
    draw();
  }

  // The 80 direction cells on an azimuth-elevation map, shaded by their sample count.
  function coverageMap(id, title, cov) {
    const axes = ["azimuth (deg)", "elevation (deg)"];
    const f = figure(id, title, axes);
    if (!f) return;
    const w = only ? 1000 : 720, h = w / 2;
    const canvas = el("canvas", { width: w + 60, height: h + 50, class: "coverage" }, f);
    el("div", { class: "axis-titles" }, f, "axes: " + axes.join(", ") + " · " + cov.describe);
    const ctx = canvas.getContext("2d");
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, w + 60, h + 50);
    const max = Math.max(1, ...cov.cells.map((c) => c.count));
    const px = (az) => 50 + ((az + 180) / 360) * w, py = (el) => 10 + ((90 - el) / 180) * h;
    // Each cell as a disc at its centre (area-true in spirit: the cells are near-equal);
    // polygons would tear at the +-180 deg seam and smear at the poles.
    for (const cell of cov.cells) {
      const share = cell.count / max;
      ctx.beginPath();
      ctx.arc(px(cell.az), py(cell.el), w / 36, 0, 2 * Math.PI);
      ctx.fillStyle = cell.count ? "rgba(44,160,44," + (0.3 + 0.7 * share) + ")" : "rgba(214,39,40,0.45)";
      ctx.fill();
      ctx.strokeStyle = "#666";
      ctx.stroke();
    }
    ctx.strokeStyle = "#ccc";
    ctx.strokeRect(50, 10, w, h);
    ctx.fillStyle = "#000";
    ctx.fillText(axes[0], 50 + w / 2 - 30, h + 42);
    ctx.save();
    ctx.translate(12, 10 + h / 2 + 40);
    ctx.rotate(-Math.PI / 2);
    ctx.fillText(axes[1], 0, 0);
    ctx.restore();
    for (const az of [-180, -90, 0, 90, 180]) ctx.fillText(String(az), px(az) - 10, h + 25);
    for (const elv of [-90, 0, 90]) ctx.fillText(String(elv), 25, py(elv) + 4);
  }

  function table(parent, header, rows) {
    const t = el("table", {}, parent);
    const tr = el("tr", {}, t);
    header.forEach((h) => el("th", {}, tr, h));
    rows.forEach((r) => {
      const row = el("tr", {}, t);
      r.forEach((v) => el("td", {}, row, typeof v === "number" ? v.toPrecision(6) : v));
    });
    return t;
  }

  function number(v) {
    return Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(4) : v.toPrecision(6);
  }

  // ---- the page ----
  if (!only) {
    const s = document.getElementById("summary");
    for (const item of data.summary) {
      const d = el("div", { class: "status " + item.status }, s);
      el("strong", {}, d, item.sensor + ": " + item.status);
      if (item.reasons.length) {
        const ul = el("ul", {}, d);
        item.reasons.forEach((r) => el("li", {}, ul, r));
      }
    }
    const p = document.getElementById("parameters");
    for (const [name, sensor] of Object.entries(data.sensors)) {
      const c = sensor.calibration;
      if (!c) continue;
      const reference = name === "gyroscope" ? "" : ", reference " + number(c.reference) + " " + c.unit;
      el("h3", {}, p, name + " (" + c.method + reference + "): x_hat = A (x_m - b), value ± standard error");
      const pm = (v, se) => number(v) + (se !== undefined ? " ± " + number(se) : "");
      const rows = [];
      for (let r = 0; r < 3; r++) {
        const row = ["row " + r];
        for (let k = 0; k < 3; k++) row.push(pm(c.A[r][k], c.A_std ? c.A_std[r][k] : undefined));
        row.push(pm(c.b[r], c.b_std ? c.b_std[r] : undefined));
        rows.push(row);
      }
      table(p, ["", "A[·][0]", "A[·][1]", "A[·][2]", "b"], rows);
    }
    if (data.imu) {
      const m = data.imu, box = document.getElementById("imu");
      box.parentElement.hidden = false;
      el("p", {}, box, "Initial still period " + m.initial[0].toFixed(1) + "-" + m.initial[1].toFixed(1) + " s (" +
        m.initial_source + "); " + m.poses + " still poses at " + m.threshold_factor + " x the noise variance" +
        (m.dip_deg !== undefined ? "; dip " + m.dip_deg.toFixed(3) + " +- " + m.dip_std_deg.toFixed(3) + " deg" : "") + ".");
      table(box, ["threshold (x noise variance)", "poses", "accelerometer RMS of 1 - |a|/g"],
        m.sweep.map(([f, n, r]) => [String(f), String(n), r > 0 ? r.toExponential(3) : "not fitted"]));
      if (m.warnings.length) {
        const ul = el("ul", {}, box);
        m.warnings.forEach((w) => el("li", {}, ul, w));
      }
    }
    const cmp = document.getElementById("comparison");
    for (const [name, sensor] of Object.entries(data.sensors)) {
      if (!sensor.rms_table) continue;
      el("h3", {}, cmp, name);
      table(cmp, sensor.rms_table.columns, sensor.rms_table.rows);
    }
  }

  if (data.timeseries) {
    const ts = data.timeseries;
    const shade = (u) => {
      const ctx = u.ctx;
      ctx.save();
      ctx.fillStyle = "rgba(44,160,44,0.15)";
      for (const [a, b] of ts.still) {
        const x0 = u.valToPos(a, "x", true), x1 = u.valToPos(b, "x", true);
        ctx.fillRect(x0, u.bbox.top, x1 - x0, u.bbox.height);
      }
      ctx.restore();
    };
    const title = ts.still.length ? ": recording, still intervals shaded" : ": recording";
    // One plot per sensor; their cursors move together, so a still pose reads across all.
    for (const [name, s] of Object.entries(ts.sensors)) {
      const series = Object.entries(s.series).map(([label, values]) => ({ label: label, values: values }));
      linePlot("timeseries-" + name, name + title, ts.x_label, s.unit, s.t, series,
        { hooks: { drawClear: [shade] }, cursor: { sync: { key: "timeseries" } } });
    }
  }
  for (const [name, sensor] of Object.entries(data.sensors)) {
    if (sensor.cloud) {
      const cl = sensor.cloud;
      cloud(name + "-before", name + ": samples before calibration (raw)", cl.raw, cl.raw_unit, 0, cl.raw_centre);
      if (cl.calibrated) cloud(name + "-after", name + ": after calibration, with the reference sphere", cl.calibrated, cl.unit, cl.reference);
    }
    if (sensor.norm_error) {
      const ne = sensor.norm_error;
      const series = Object.entries(ne.methods).map(([label, values]) => ({ label: label, values: values, points: true }));
      linePlot(name + "-norm-error", name + ": 1 - |x_hat| / reference per sample, each method", "sample", "1 - |x_hat| / ref", ne.index, series);
    }
    if (sensor.coverage) coverageMap(name + "-coverage", name + ": coverage of the sphere of directions", sensor.coverage);
    if (sensor.turn_coverage) {
      const tc = sensor.turn_coverage;
      linePlot(name + "-coverage", name + ": coverage of the turn (" + tc.describe + ")", "heading (deg)", "samples per 10 deg",
        tc.heading, [{ label: "samples", values: tc.counts }], { fromZero: true });
    }
  }
  if (data.thermal) {
    for (const [name, th] of Object.entries(data.thermal)) {
      for (const [axis, a] of Object.entries(th.axes)) {
        linePlot(name + "-thermal-" + axis,
          name + " " + axis + ": bias against temperature (one-minute still means), fit of order " + th.order + " with its 2-sigma band",
          "temperature (deg C)", "bias - bias(" + th.T_ref.toFixed(1) + " deg C) (" + th.unit + ")", th.T, [
            { label: "one-minute means", values: a.points, points: true, colour: colours[0] },
            { label: "fit", values: a.fit, colour: colours[1] },
            { label: "-2 sigma", values: a.lo, colour: colours[1], dash: [4, 4] },
            { label: "+2 sigma", values: a.hi, colour: colours[1], dash: [4, 4] },
          ]);
      }
    }
  }
  if (data.allan) {
    const a = data.allan;
    const series = [];
    ["x", "y", "z"].forEach((k, i) => {
      series.push({ label: "ADEV " + k, values: a.adev[k], colour: colours[i] });
      series.push({ label: "fit " + k, values: a.model[k], colour: colours[i], dash: [5, 4] });
    });
    linePlot("allan", "Allan deviation of the " + a.sensor + " (" + a.source + ") with the fitted noise terms", "tau (s)", "ADEV (" + a.unit + ")", a.tau, series, { log: true });
    // What the fit left out or could not explain, under the figure.
    const f = document.getElementById("allan");
    if (f && a.notes) a.notes.forEach((n) => el("p", { class: "note" }, f, n));
  }
  if (only) document.body.classList.add("only");
  window.triaxReady = true;
})();

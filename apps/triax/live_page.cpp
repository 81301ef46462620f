#include "live_page.hpp"

namespace triax::cli {

const std::string& live_page() {
  static const std::string page = R"html(<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>triax live</title>
<link rel="icon" href="data:,">
<style>
  body { font: 14px system-ui, sans-serif; margin: 1.5em; color: #222; }
  h1 { font-size: 1.3em; margin: 0 0 .3em; }
  #status { display: inline-block; padding: .2em .7em; border-radius: .3em; font-weight: bold; background: #e6a23c;
            color: white; }
  #status.determined { background: #3a9d5d; }
  #status.waiting { background: #999; }
  .row { display: flex; gap: 2em; flex-wrap: wrap; margin-top: 1em; }
  figure { margin: 0; }
  figcaption { color: #555; margin-bottom: .3em; }
  canvas { border: 1px solid #ddd; }
  #next { font-size: 1.1em; margin-top: .6em; }
  #lacking { color: #a0522d; margin: .4em 0 0 1.2em; padding: 0; }
  table { border-collapse: collapse; }
  td { padding: .1em .8em .1em 0; vertical-align: top; }
</style>
</head>
<body>
<h1>triax live <span id="source"></span></h1>
<div><span id="status" class="waiting">waiting for samples</span> <span id="samples"></span></div>
<ul id="lacking"></ul>
<div id="next"></div>
<div class="row">
  <figure><figcaption><span id="cloud_of">the cloud</span> (calibrated): x-y, x-z, y-z</figcaption>
    <canvas id="cloud" width="600" height="200"></canvas></figure>
  <figure><figcaption>coverage: elevation +90 (top) to -90 against azimuth from +x; grey cells are empty</figcaption>
    <canvas id="map" width="432" height="162"></canvas></figure>
</div>
<div class="row"><table id="figures"></table></div>
<script>
"use strict";
const $ = (id) => document.getElementById(id);
function drawCloud(points) {
  const c = $("cloud"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const pairs = [[0, 1], [0, 2], [1, 2]];
  pairs.forEach(([i, j], k) => {
    const cx = 100 + 200 * k, cy = 100, r = 90;
    g.strokeStyle = "#ccc";
    g.beginPath(); g.arc(cx, cy, r, 0, 2 * Math.PI); g.stroke();
    g.fillStyle = "rgba(31, 119, 180, 0.5)";
    const size = points.length < 200 ? 6 : 2;  // a few still poses, or a cloud of samples
    for (const p of points) g.fillRect(cx + r * p[i] - size / 2, cy - r * p[j] - size / 2, size, size);
  });
}
function drawMap(rows) {
  const c = $("map"), g = c.getContext("2d");
  const h = c.height / rows.length, w = c.width / rows[0].length;
  rows.forEach((row, r) => {
    for (let k = 0; k < row.length; k++) {
      g.fillStyle = row[k] === "#" ? "#3a9d5d" : "#ddd";
      g.fillRect(k * w, r * h, w - 1, h - 1);
    }
  });
}
function show(s) {
  window.triaxLive = s;
  $("source").textContent = "— " + s.source;
  $("samples").textContent = `${s.samples} samples in ${s.seconds.toFixed(0)} s` +
      (s.passed_over ? `, ${s.passed_over} line${s.passed_over === 1 ? "" : "s"} passed over` : "");
  const status = $("status");
  const lacking = $("lacking");
  lacking.replaceChildren();
  if (s.determined) {
    status.textContent = "determined"; status.className = "determined";
  } else if (s.judged) {
    status.textContent = "not yet"; status.className = "";
    for (const l of s.lacking) { const li = document.createElement("li"); li.textContent = l; lacking.append(li); }
  } else {
    status.textContent = "no fit yet"; status.className = "waiting";
  }
  $("next").textContent = s.advice ? "next: " + s.advice : "";
  drawMap(s.map);
  drawCloud(s.cloud);
  $("cloud_of").textContent = s.cloud_of;
  const rows = [["coverage", s.coverage_line]];
  if (s.fit_error) rows.push(["no fit yet", s.fit_error]);
  for (const f of s.figures) rows.push(f);
  const table = $("figures");
  table.replaceChildren();
  for (const [k, v] of rows) {
    const tr = table.insertRow();
    tr.insertCell().textContent = k;
    tr.insertCell().textContent = v;
  }
  window.triaxUpdates = (window.triaxUpdates || 0) + 1;
}
const events = new EventSource("/events");
events.onmessage = (e) => show(JSON.parse(e.data));
</script>
</body>
</html>
)html";
  return page;
}

}  // namespace triax::cli

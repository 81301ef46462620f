// The browser test of `triax report`: a simulated recording of about 10^5 samples with all
// three sensors is reported (calibrated together, --imu; with --png), then opened in
// Debian's Chromium, headless,
// through playwright-core. It fails on any console error, on a figure whose canvas stays
// blank or whose axis titles are missing, on a file over 5 MB, or on a missing PNG. It
// saves a full-page screenshot as a test artefact and prints the time to a drawn page.
//
//   node report.test.mjs TRIAX_BINARY ARTEFACT_DIR
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

import { launch, openDrawn } from "./open_page.mjs";

const [triax, artefacts] = process.argv.slice(2);
if (!triax || !artefacts) {
  console.error("usage: node report.test.mjs TRIAX_BINARY ARTEFACT_DIR");
  process.exit(2);
}
fs.mkdirSync(artefacts, { recursive: true });
const rec = path.join(artefacts, "report-input.csv");
const html = path.join(artefacts, "report.html");
const pngDir = path.join(artefacts, "report-png");
fs.rmSync(pngDir, { recursive: true, force: true });
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

// 30 s at rest and 194 poses: 998 s at 100 Hz, 99 800 samples.
execFileSync(triax, ["simulate", "imu", "--seed", "1", "--poses", "194", "-o", rec], { stdio: "inherit" });
execFileSync(triax, ["report", rec, "--imu", "-o", html, "--png", pngDir], { stdio: "inherit" });
const bytes = fs.statSync(html).size;
check(bytes < 5e6, `the report is ${bytes} bytes, over 5 MB`);

const { browser, page, errors } = await launch();
const drawnMs = await openDrawn(page, path.resolve(html));

const figures = await page.evaluate(() =>
  Object.entries(window.triaxFigures).map(([id, f]) => {
    let inked = 0, canvases = 0;
    for (const c of f.element.querySelectorAll("canvas")) {
      canvases++;
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) inked++;
      }
    }
    // The tick labels uPlot drew on each log axis (distr 3).
    const logTicks = [];
    if (f.plot) {
      f.plot.axes.forEach((a) => {
        const scale = f.plot.scales[a.scale];
        if (scale && scale.distr === 3 && a._values) logTicks.push({ scale: a.scale, labels: a._values.map(String) });
      });
    }
    return { id, title: f.title, axes: f.axes, canvases, inked, logTicks };
  })
);
const expected = ["timeseries-accelerometer", "timeseries-gyroscope", "timeseries-magnetometer", "accelerometer-before", "accelerometer-after", "accelerometer-norm-error",
                  "magnetometer-before", "magnetometer-after", "magnetometer-norm-error", "magnetometer-coverage", "allan"];
for (const id of expected) check(figures.some((f) => f.id === id), `figure ${id} is missing`);
for (const f of figures) {
  check(f.canvases > 0, `${f.id}: no canvas`);
  check(f.inked > 500, `${f.id}: the canvas is blank (${f.inked} inked pixels)`);
  check(f.title && f.title.length > 0, `${f.id}: no title`);
  check(f.axes.length >= 2 && f.axes.every((a) => typeof a === "string" && a.length > 0), `${f.id}: axis titles missing`);
}
// Every log axis labels its ticks with distinct, non-zero numbers (uPlot's own labels made
// every tick below 10^-3 "0").
const logAxes = figures.flatMap((f) => f.logTicks.map((t) => ({ id: f.id, ...t })));
check(logAxes.length >= 2, `only ${logAxes.length} log axes found (the Allan figure has two)`);
for (const a of logAxes) {
  const shown = a.labels.filter((l) => l !== "");
  check(shown.length >= 2, `${a.id} ${a.scale}: ${shown.length} tick labels`);
  check(shown.every((l) => l !== "0" && Number.isFinite(Number(l.replace("\u00d71e", "e")))),
        `${a.id} ${a.scale}: a tick label is zero or not a number: ${shown.join(", ")}`);
  check(new Set(shown).size === shown.length, `${a.id} ${a.scale}: repeated tick labels: ${shown.join(", ")}`);
}
const summary = await page.$$eval(".status", (els) => els.map((e) => e.querySelector("strong").textContent));
check(summary.length === 3, `the summary lists ${summary.length} sensors, not 3`);
const tables = await page.$$eval("#parameters table", (t) => t.length);
check(tables === 3, `${tables} parameter tables, not 3`);
const sweep = await page.$$eval("#imu table tr", (rows) => rows.length);
check(sweep === 11, `the threshold sweep table has ${sweep} rows, not 1 + 10`);
check(errors.length === 0, "console errors: " + errors.join(" | "));
await page.screenshot({ path: path.join(artefacts, "report.png"), fullPage: true });
await browser.close();

for (const f of figures) {
  const png = path.join(pngDir, f.id + ".png");
  const ok = fs.existsSync(png) && fs.statSync(png).size > 5000 &&
             fs.readFileSync(png).subarray(1, 4).toString() === "PNG";
  check(ok, `--png did not write ${png}`);
}

console.log(JSON.stringify({ bytes, drawn_ms: drawnMs, figures: figures.map((f) => [f.id, f.inked]) }));
if (failures.length) {
  console.error("FAILED:\n  " + failures.join("\n  "));
  process.exit(1);
}
console.log(`report ok: ${figures.length} figures drawn in ${drawnMs} ms, ${(bytes / 1e6).toFixed(2)} MB`);

// The browser test of the fleet page: a dozen simulated magnetometer units (one with a planted
// hard iron ten times the rest's, one whose file breaks off) calibrated by `python3 -m
// triax.fleet calibrate` on a LocalCluster, then `report`, opened in Debian's Chromium through
// playwright-core. It fails on any console error, on a figure left blank or without axis
// titles, on the planted unit not marked (or another marked) in its offset's figure, on the
// outlier's link to its unit report not leading to a page, and on the failure not listed with
// its reason.
//
//   PYTHONPATH=build/python node fleet.test.mjs PYTHON TRIAX_BINARY ARTEFACT_DIR
import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

import { launch, openDrawn } from "./open_page.mjs";

const [python, triax, artefacts] = process.argv.slice(2);
if (!python || !triax || !artefacts) {
  console.error("usage: node fleet.test.mjs PYTHON TRIAX_BINARY ARTEFACT_DIR");
  process.exit(2);
}
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

const units = path.join(artefacts, "fleet-units");
const results = path.join(artefacts, "fleet-results");
fs.rmSync(units, { recursive: true, force: true });
fs.rmSync(results, { recursive: true, force: true });
fs.mkdirSync(units, { recursive: true });
const simulate = (name, extra) =>
  execFileSync(triax, ["simulate", "tumble", "--duration", "30", "--sensors", "mag", "-o", path.join(units, name + ".csv"),
                       ...extra]);
for (let s = 1; s <= 12; s++) simulate(`unit-${String(s).padStart(2, "0")}`, ["--seed", String(s)]);
simulate("unit-planted", ["--seed", "99", "--hard-iron", "300"]);
const good = fs.readFileSync(path.join(units, "unit-01.csv"), "utf8").split("\n").slice(0, 40).join("\n");
fs.writeFileSync(path.join(units, "unit-broken.csv"), good + "\n0.4,12.5,x,3\n");

const run = spawnSync(python, ["-m", "triax.fleet", "calibrate", "mag", units, "-o", results, "--workers", "2",
                               "--method", "li"], { encoding: "utf8" });
check(run.status === 1, `fleet calibrate exited ${run.status} (1 expected: a unit failed): ${run.stderr}`);
execFileSync(python, ["-m", "triax.fleet", "report", results], { stdio: "inherit" });
const html = path.join(results, "fleet.html");

const { browser, page, errors } = await launch();
await openDrawn(page, path.resolve(html));
const figures = await page.evaluate(() =>
  Object.entries(window.triaxFigures).map(([id, f]) => {
    let inked = 0;
    for (const c of f.element.querySelectorAll("canvas")) {
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200)) inked++;
    }
    return { id, title: f.title, axes: f.axes, inked, outliers: f.outliers };
  })
);
for (const id of ["mag-b_x", "mag-b_y", "mag-b_z", "mag-A_00", "mag-A_11", "mag-A_22"]) {
  check(figures.some((f) => f.id === id), `figure ${id} is missing`);
}
for (const f of figures) {
  check(f.inked > 300, `${f.id}: the canvas is blank (${f.inked} inked pixels)`);
  check(f.axes.length === 2 && f.axes.every((a) => a.length > 0), `${f.id}: axis titles missing`);
  check(f.outliers.every((u) => u === "unit-planted"), `${f.id}: marks ${f.outliers.join(", ")} as outliers`);
}
const offsets = figures.filter((f) => f.id.startsWith("mag-b_"));
check(offsets.some((f) => f.outliers.includes("unit-planted")), "no offset figure marks the planted unit");
const outlierLinks = await page.$$eval("#outliers a", (as) => as.map((a) => [a.textContent, a.getAttribute("href")]));
check(outlierLinks.length === 1 && outlierLinks[0][0] === "unit-planted",
      `the outlier table links ${JSON.stringify(outlierLinks)}`);
if (outlierLinks.length === 1) {
  const target = path.resolve(results, outlierLinks[0][1]);
  check(target.endsWith(".html") && fs.existsSync(target), `the outlier's report ${target} is not there`);
}
const failureRows = await page.$$eval("#failures tr", (rows) => rows.map((r) => r.textContent));
check(failureRows.length === 2 && failureRows[1].includes("unit-broken") && failureRows[1].includes("expected a number"),
      `the failures table: ${JSON.stringify(failureRows)}`);
const yieldText = await page.$eval("#yield", (e) => e.textContent);
check(yieldText.includes("14 units") && yieldText.includes("1 failed"), `the yield says: ${yieldText}`);
check(errors.length === 0, "console errors: " + errors.join(" | "));
await page.screenshot({ path: path.join(artefacts, "fleet.png"), fullPage: true });
await browser.close();

if (failures.length) {
  console.error("FAILED:\n  " + failures.join("\n  "));
  process.exit(1);
}
console.log(`fleet page ok: ${figures.length} figures, ${(fs.statSync(html).size / 1e6).toFixed(2)} MB`);

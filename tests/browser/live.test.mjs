// The browser test of `triax live --serve`: a simulated tumble streamed into a FIFO, the
// upper hemisphere first, then the whole tumble at 5000 samples a second. The page, in
// Debian's Chromium (headless, through playwright-core), must update as the samples come,
// show the gap and where to turn while the lower hemisphere is missing, and "determined"
// once the whole sphere is in; no console errors, its canvases drawn. Ctrl-C then ends
// triax live with CAL.json written. Screenshots of both states are saved as artefacts.
//
//   node live.test.mjs TRIAX_BINARY ARTEFACT_DIR
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

import { launch } from "./open_page.mjs";
import { fifoWriter, inkedCanvases, openLivePage, startLive } from "./live_session.mjs";

const [triax, artefacts] = process.argv.slice(2);
if (!triax || !artefacts) {
  console.error("usage: node live.test.mjs TRIAX_BINARY ARTEFACT_DIR");
  process.exit(2);
}
fs.mkdirSync(artefacts, { recursive: true });
const work = fs.mkdtempSync(path.join(artefacts, "live-"));
const rec = path.join(work, "tumble.csv"), truth = path.join(work, "truth.json");
const fifo = path.join(work, "stream"), cal = path.join(work, "cal.json");
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

execFileSync(triax, ["simulate", "tumble", "--seed", "3", "--sensors", "mag", "--duration", "300", "-o", rec,
                     "--truth", truth], { stdio: "inherit" });
const t = JSON.parse(fs.readFileSync(truth, "utf8")).magnetometer;
const lines = fs.readFileSync(rec, "utf8").trim().split("\n");
const header = lines[0], rows = lines.slice(1);
// The rows whose true field direction has z > 0: h = A (x - b).
const upper = rows.filter((line) => {
  const x = line.split(",").slice(1).map(Number).map((v, k) => v - t.b[k]);
  return t.A[2][0] * x[0] + t.A[2][1] * x[1] + t.A[2][2] * x[2] > 0;
});
execFileSync("mkfifo", [fifo]);

const session = await startLive(triax, ["--input", fifo, "-o", cal]);
const { stream, write } = fifoWriter(fifo);

const { browser, page, errors } = await launch();
await openLivePage(page, session);
const updatesAtStart = await page.evaluate(() => window.triaxUpdates || 0);

// 1. The upper hemisphere only: the gap, and where to turn.
await write([header, ...upper], 20000);
try {
  await page.waitForFunction(
    (n) => window.triaxLive && window.triaxLive.samples === n && window.triaxLive.judged &&
           document.getElementById("next").textContent.includes("-z points along the field"),
    upper.length, { timeout: 60000 });
} catch {
  failures.push(`the page never showed the missing -z with all ${upper.length} upper samples in: ` +
                JSON.stringify(await page.evaluate(() => window.triaxLive && { ...window.triaxLive, cloud: [] })));
}
const gap = await page.evaluate(() => ({
  status: document.getElementById("status").textContent,
  lacking: document.getElementById("lacking").textContent,
  updates: window.triaxUpdates,
}));
check(gap.status === "not yet", `with the lower hemisphere missing the status says "${gap.status}", not "not yet"`);
check(gap.lacking.includes("coverage"), `the lacking list does not name the coverage: "${gap.lacking}"`);
check(gap.updates > updatesAtStart + 1, `the page updated ${gap.updates - updatesAtStart} times`);
await page.screenshot({ path: path.join(artefacts, "live-gap.png"), fullPage: true });

// 2. The whole tumble: determined.
await write(rows, 5000);
try {
  await page.waitForFunction(() => document.getElementById("status").textContent === "determined", null,
                             { timeout: 60000 });
} catch {
  failures.push("the page never said determined: " +
                JSON.stringify(await page.evaluate(() => window.triaxLive && { ...window.triaxLive, cloud: [] })));
}
const drawn = await inkedCanvases(page);
for (const c of drawn) check(c.inked > 1000, `canvas ${c.id} is nearly blank (${c.inked} pixels)`);
await page.screenshot({ path: path.join(artefacts, "live-determined.png"), fullPage: true });
await browser.close();
check(errors.length === 0, "console errors: " + errors.join("; "));

// Ctrl-C: the best fit so far, written.
session.live.kill("SIGINT");
const { code } = await session.exited;
stream.destroy();
check(code === 0, `triax live exited with ${code} after Ctrl-C:\n${session.said}`);
check(/live: interrupted: /.test(session.said), "no 'interrupted' in what triax live said:\n" + session.said);
check(fs.existsSync(cal), "no CAL.json after Ctrl-C");

if (failures.length) {
  console.error("FAILED:\n  " + failures.join("\n  "));
  process.exit(1);
}
console.log(`live page: gap shown after ${upper.length} samples, determined after the whole tumble; ` +
            `${gap.updates} updates by then`);
fs.rmSync(work, { recursive: true, force: true });

// The browser test of `triax live --sensor accel --serve`: 30 simulated still poses streamed
// into a FIFO at 3000 rows a second. The page, in Debian's Chromium (headless), must show the
// poses as they come (their count and the faces up), name the face to rest it on while one is
// missing, show the fit's tilt error, and say "determined" before the poses run out; no
// console errors, its canvases drawn. The end of the stream then ends triax live with
// CAL.json written. A screenshot of the determined page is saved as an artefact.
//
//   node live_poses.test.mjs TRIAX_BINARY ARTEFACT_DIR
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

import { launch } from "./open_page.mjs";
import { fifoWriter, inkedCanvases, openLivePage, startLive } from "./live_session.mjs";

const [triax, artefacts] = process.argv.slice(2);
if (!triax || !artefacts) {
  console.error("usage: node live_poses.test.mjs TRIAX_BINARY ARTEFACT_DIR");
  process.exit(2);
}
fs.mkdirSync(artefacts, { recursive: true });
const work = fs.mkdtempSync(path.join(artefacts, "live-poses-"));
const rec = path.join(work, "poses.csv"), fifo = path.join(work, "stream"), cal = path.join(work, "cal.json");
const failures = [];
const check = (ok, what) => {
  if (!ok) failures.push(what);
};

execFileSync(triax, ["simulate", "multi-position", "--seed", "11", "--poses", "30", "--sensors", "accel", "-o", rec],
             { stdio: "inherit" });
const lines = fs.readFileSync(rec, "utf8").trim().split("\n");
execFileSync("mkfifo", [fifo]);
const session = await startLive(triax, ["--sensor", "accel", "--input", fifo, "-o", cal]);
const { stream, write } = fifoWriter(fifo);

const { browser, page, errors } = await launch();
await openLivePage(page, session);
// What the page showed on the way: the face named while missing, the poses counted.
await page.evaluate(() => {
  window.seen = { faceAdvice: false, poses: 0 };
  new MutationObserver(() => {
    const next = document.getElementById("next").textContent;
    if (/rest it still with [+-][xyz] pointing up/.test(next)) window.seen.faceAdvice = true;
    const m = /(\d+) still poses?/.exec(window.triaxLive ? window.triaxLive.coverage_line : "");
    if (m && m[1]) window.seen.poses = Math.max(window.seen.poses, Number(m[1]));
  }).observe(document.body, { subtree: true, childList: true, characterData: true });
});
const writing = write(lines, 3000);
try {
  await page.waitForFunction(() => document.getElementById("status").textContent === "determined", null,
                             { timeout: 120000 });
} catch {
  failures.push("the page never said determined: " +
                JSON.stringify(await page.evaluate(() => window.triaxLive && { ...window.triaxLive, cloud: [] })));
}
const shown = await page.evaluate(() => ({
  seen: window.seen,
  figures: document.getElementById("figures").textContent,
  caption: document.getElementById("cloud_of").textContent,
  samples: window.triaxLive ? window.triaxLive.samples : 0,
}));
check(shown.seen.faceAdvice, "the page never named a face to rest it on");
check(shown.seen.poses >= 12, `the page counted at most ${shown.seen.poses} still poses`);
check(shown.figures.includes("tilt error") && shown.figures.includes("method"),
      `the figures lack the method or the tilt error: "${shown.figures}"`);
check(shown.caption.includes("still poses"), `the cloud's caption is "${shown.caption}"`);
check(shown.samples < lines.length - 1, `determined only at the end (${shown.samples} samples)`);
for (const c of await inkedCanvases(page)) check(c.inked > 100, `canvas ${c.id} is nearly blank (${c.inked} pixels)`);
await page.screenshot({ path: path.join(artefacts, "live-poses-determined.png"), fullPage: true });
await browser.close();
check(errors.length === 0, "console errors: " + errors.join("; "));

// The end of the stream: CAL.json written.
await writing;
stream.end();
const { code } = await session.exited;
check(code === 0, `triax live exited with ${code} at the end of the stream:\n${session.said}`);
check(fs.existsSync(cal), "no CAL.json at the end of the stream");

if (failures.length) {
  console.error("FAILED:\n  " + failures.join("\n  "));
  process.exit(1);
}
console.log(`live poses page: determined after ${shown.samples} of ${lines.length - 1} rows, ` +
            `${shown.seen.poses} still poses counted`);
fs.rmSync(work, { recursive: true, force: true });

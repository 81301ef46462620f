// What both browser tests do first: Debian's Chromium, headless, through playwright-core, a page
// that records every console error, and a triax page opened until it says it is drawn.
let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch {
  console.error("playwright-core is not installed: run `npm ci --prefix tests/browser` (scripts/test.sh does)");
  process.exit(1);
}

export async function launch() {
  const browser = await chromium.launch({
    executablePath: process.env.TRIAX_CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync"],
  });
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  const errors = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("requestfailed", (r) => errors.push("request failed: " + r.url()));
  return { browser, page, errors };
}

// Opens `file` and waits for window.triaxReady; returns the milliseconds it took.
export async function openDrawn(page, file) {
  const start = Date.now();
  await page.goto("file://" + file);
  await page.waitForFunction(() => window.triaxReady === true, null, { timeout: 30000 });
  return Date.now() - start;
}

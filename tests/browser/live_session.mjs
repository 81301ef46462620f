// What both live browser tests do: start `triax live ... --serve 0` and learn its port, and
// write lines into its FIFO as a device would.
import { spawn } from "node:child_process";
import fs from "node:fs";

// `args` after "live"; resolves once it says where it serves (or exits the test).
export async function startLive(triax, args) {
  const live = spawn(triax, ["live", ...args, "--serve", "0", "--quiet"], { stdio: ["ignore", "pipe", "pipe"] });
  const session = { live, said: "" };
  live.stdout.on("data", (d) => (session.said += d));
  live.stderr.on("data", (d) => (session.said += d));
  session.exited = new Promise((resolve) => live.on("exit", (code, signal) => resolve({ code, signal })));
  const serving = /serving http:\/\/127\.0\.0\.1:(\d+)\//;
  const deadline = Date.now() + 30000;
  while (!serving.test(session.said) && Date.now() < deadline) await new Promise((r) => setTimeout(r, 50));
  session.port = (session.said.match(serving) || [])[1];
  if (!session.port) {
    console.error("FAILED: triax live did not say where it serves:\n" + session.said);
    process.exit(1);
  }
  return session;
}

// The page of `session` in `page`. A refused connection while triax live still runs is tried
// again (CI once saw one, not reproduced since); if triax live has exited, the test ends with
// its exit and what it said.
export async function openLivePage(page, session) {
  const url = `http://127.0.0.1:${session.port}/`;
  let exit = null;
  session.exited.then((e) => (exit = e));
  for (let attempt = 1; ; ++attempt) {
    try {
      await page.goto(url);
      return;
    } catch (error) {
      await new Promise((r) => setTimeout(r, 500));
      if (exit || attempt === 3) {
        console.error(`FAILED: ${url} after ${attempt} attempts: ${error.message.split("\n")[0]}; triax live ` +
                      (exit ? `exited (${JSON.stringify(exit)})` : "still runs") + `, having said:\n${session.said}`);
        process.exit(1);
      }
      console.error(`${url}: ${error.message.split("\n")[0]}; triax live still runs: trying again`);
    }
  }
}

// A writer into `fifo`: write(lines, perSecond) sends them in chunks of 1/100 s.
export function fifoWriter(fifo) {
  const stream = fs.createWriteStream(fifo);
  const write = async (batch, perSecond) => {
    const chunk = Math.max(1, Math.round(perSecond / 100));
    for (let i = 0; i < batch.length; i += chunk) {
      if (!stream.write(batch.slice(i, i + chunk).join("\n") + "\n")) {
        await new Promise((r) => stream.once("drain", r));
      }
      await new Promise((r) => setTimeout(r, 10));
    }
  };
  return { stream, write };
}

// How many pixels each canvas of the page has drawn.
export async function inkedCanvases(page) {
  return page.evaluate(() => [...document.querySelectorAll("canvas")].map((c) => {
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let inked = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0) inked++;
    return { id: c.id, inked };
  }));
}

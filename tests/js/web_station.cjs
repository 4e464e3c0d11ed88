// The web ground station in headless Chromium (Debian's, driven by puppeteer-core): opens the
// page, waits until the vehicles table lists every expected vehicle and the bias plots hold
// points, SIGKILLs one deputy's process (by pid), measures in the page how long its leave took
// to show, checks that the plots keep receiving points, and saves a screenshot. Prints one
// JSON line; exits 1 on failure (a page error or console error counts as one).
//   node web_station.cjs URL VEHICLE,VEHICLE,... DEPUTY PID SCREENSHOT.png [TIMEOUT_S]
"use strict";
const fs = require("fs");
const puppeteer = require("puppeteer-core");

const [url, vehicleList, deputy, pidArg, screenshot, timeoutArg] = process.argv.slice(2);
const vehicles = (vehicleList || "").split(",").filter((v) => v);
const timeoutMs = Number(timeoutArg || 90) * 1000;
const result = { ok: false, vehicles: [], errors: [] };
let browser = null;

async function done(ok, extra) {
  Object.assign(result, extra, { ok: ok && result.errors.length === 0 });
  console.log(JSON.stringify(result));
  if (browser) await browser.close().catch(() => {});
  process.exit(result.ok ? 0 : 1);
}
setTimeout(() => done(false, { error: "timed out" }), timeoutMs + 10000);

function chromium() {
  for (const p of [process.env.CHROMIUM, "/usr/bin/chromium", "/usr/lib/chromium/chromium"])
    if (p && fs.existsSync(p)) return p;
  throw new Error("no chromium (scripts/setup installs Debian's)");
}

(async () => {
  browser = await puppeteer.launch({
    executablePath: chromium(),
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
  });
  const page = await browser.newPage();
  page.on("pageerror", (e) => result.errors.push(`pageerror: ${e.message}`));
  page.on("console", (m) => { if (m.type() === "error") result.errors.push(`console: ${m.text()}`); });
  await page.setViewport({ width: 1500, height: 1300 });
  await page.goto(url, { waitUntil: "load", timeout: timeoutMs });
  const wait = (fn, arg) => page.waitForFunction(fn, { timeout: timeoutMs, polling: 50 }, arg);

  // Every vehicle in the table (its row), online, and points in the bias plots.
  await wait((ids) => ids.every((id) => {
    const row = document.getElementById("v-" + id);
    return row && row.dataset.online === "true";
  }), vehicles);
  await wait(() => window.__station.plotted >= 40);  // 20 s of nav/state
  result.vehicles = await page.$$eval("#vehicles tbody tr", (rows) => rows.map((r) => r.cells[0].textContent));
  result.roles = await page.evaluate(() => Object.fromEntries(Object.values(window.__station.vehicles).map((v) => [v.id, v.role])));
  const before = await page.evaluate(() => window.__station.plotted);

  // The leave: the time from the kill to the page showing it, on the page's clock.
  const killedMs = Date.now();
  process.kill(Number(pidArg), "SIGKILL");
  await wait(([d, t]) => window.__station.leaves[d] >= t && document.getElementById("v-" + d) &&
                    document.getElementById("v-" + d).querySelector(".svc.down") !== null, [deputy, killedMs]);
  const shownMs = await page.evaluate((d) => window.__station.leaves[d], deputy);
  result.leave_ms = shownMs - killedMs;

  // The plots keep receiving points; the alarm is listed.
  await wait((n) => window.__station.plotted > n + 3, before);
  await wait((d) => [...document.querySelectorAll("#alarms li")].some((li) => li.textContent.includes(d)), deputy);
  result.points_before_kill = before;
  result.points = await page.evaluate(() => window.__station.plotted);
  result.alarms = await page.$$eval("#alarms li", (lis) => lis.map((li) => li.textContent));
  await page.screenshot({ path: screenshot, fullPage: true });
  // The station takes no requests: this one is refused, answered and counted by the monitor.
  result.answer = await page.evaluate(() => new Promise((resolve) => {
    const ws = new WebSocket(`ws://${location.host}/ws`, "coopnav.station.v1");
    ws.onmessage = (ev) => { const m = JSON.parse(ev.data); if (m.type === "error") { ws.close(); resolve(m.text); } };
    ws.onopen = () => ws.send("{\"op\":\"subscribe\"}");
  }));
  result.screenshot = screenshot;
  const listed = vehicles.every((v) => result.vehicles.includes(v));
  await done(listed && result.leave_ms >= 0 && result.leave_ms <= 2000 && result.answer !== undefined, {});
})().catch((e) => done(false, { error: String(e && e.stack ? e.stack : e) }));

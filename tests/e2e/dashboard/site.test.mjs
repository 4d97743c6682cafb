// End to end: aura-site (the site dashboard) in Debian's headless Chromium, driven by
// playwright-core. The test starts its own Mosquitto broker (a password file and an ACL:
// the site's user may only read aura/#), starts aura-site against it, and publishes as two
// cells would (`mosquitto_pub`, retained statuses, a decision). Asserted on the page:
//   1. two cell cards, in name order, each with its state (running, finished), the state's
//      colour (they differ), the last decision and the decision count;
//   2. a new message changes the page without a reload: cell_b's will-like "offline" status
//      turns its card offline, and a new decision of cell_a shows as its last, counted;
//   3. nothing failed on the page and nothing loaded from elsewhere.
// A screenshot goes to OUT_DIR/site.png.
//
// usage: node site.test.mjs AURA_SITE OUT_DIR
// Exit 0 pass, 1 fail, 77 skipped (no Chromium, mosquitto or mosquitto_pub).
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import net from "node:net";
import os from "node:os";
import path from "node:path";
import { createRequire } from "node:module";

const [auraSite, outDir] = process.argv.slice(2);
if (!auraSite || !outDir) {
  console.error("usage: node site.test.mjs AURA_SITE OUT_DIR");
  process.exit(2);
}
const chromium = process.env.AURA_CHROMIUM || "/usr/bin/chromium";
const which = (name, extra = []) =>
  [...(process.env.PATH || "").split(":"), ...extra].map((d) => path.join(d, name)).find((f) => fs.existsSync(f));
const mosquitto = which("mosquitto", ["/usr/sbin"]);
const mosquittoPub = which("mosquitto_pub");
const mosquittoPasswd = which("mosquitto_passwd");
for (const [what, found] of [[`Chromium at ${chromium}`, fs.existsSync(chromium)], ["mosquitto", mosquitto],
                             ["mosquitto_pub", mosquittoPub], ["mosquitto_passwd", mosquittoPasswd]]) {
  if (!found) {
    console.log(`SKIP: no ${what} (scripts/setup.sh installs chromium, mosquitto and mosquitto-clients)`);
    process.exit(77);
  }
}
const require = createRequire(import.meta.url);
let playwright;
try {
  playwright = require("playwright-core");
} catch {
  console.error("FAIL: playwright-core is not installed; run `npm ci` in tests/e2e/dashboard (scripts/setup.sh does)");
  process.exit(1);
}

fs.rmSync(outDir, { recursive: true, force: true });
fs.mkdirSync(outDir, { recursive: true });
const timeoutMs = 20000;

function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.on("error", reject);
    server.listen(0, "127.0.0.1", () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

async function waitForPort(port, ms) {
  const deadline = Date.now() + ms;
  while (Date.now() < deadline) {
    const ok = await new Promise((resolve) => {
      const socket = net.connect(port, "127.0.0.1", () => { socket.end(); resolve(true); });
      socket.on("error", () => resolve(false));
    });
    if (ok) return;
    await new Promise((r) => setTimeout(r, 50));
  }
  throw new Error(`nothing listens on port ${port} after ${ms} ms`);
}

// The broker: the site's user reads aura/#, the cells' user writes it.
async function startBroker() {
  const port = await freePort();
  const passwd = path.join(outDir, "passwd");
  fs.writeFileSync(passwd, "");
  execFileSync(mosquittoPasswd, ["-b", passwd, "site", "site-secret"]);
  execFileSync(mosquittoPasswd, ["-b", passwd, "cells", "cells-secret"]);
  fs.writeFileSync(path.join(outDir, "acl"), "user site\ntopic read aura/#\n\nuser cells\ntopic readwrite aura/#\n");
  const conf = path.join(outDir, "mosquitto.conf");
  fs.writeFileSync(conf, [`listener ${port} 127.0.0.1`, "allow_anonymous false", `password_file ${passwd}`,
                          `acl_file ${path.join(outDir, "acl")}`, "persistence false",
                          `log_dest file ${path.join(outDir, "mosquitto.log")}`,
                          ...(process.getuid() === 0 ? ["user root"] : []), ""].join("\n"));
  const child = spawn(mosquitto, ["-c", conf], { stdio: "ignore" });
  await waitForPort(port, 20000);
  return { child, port };
}

function startSite(brokerPort) {
  const child = spawn(auraSite, ["--listen", "127.0.0.1:0", "--broker", `127.0.0.1:${brokerPort}`,
                                 "--username", "site", "--password-env", "AURA_E2E_SITE_PASSWORD"],
                      { env: { ...process.env, AURA_E2E_SITE_PASSWORD: "site-secret" }, stdio: ["ignore", "pipe", "pipe"] });
  const log = fs.createWriteStream(path.join(outDir, "aura-site.log"));
  child.stdout.pipe(log);
  child.stderr.pipe(log);
  const url = new Promise((resolve, reject) => {
    let text = "";
    child.stdout.on("data", (chunk) => {
      text += chunk;
      const m = text.match(/site: (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve(m[1]);
    });
    child.on("exit", (code) => reject(new Error(`aura-site exited (${code}) before serving; see ${outDir}/aura-site.log`)));
    setTimeout(() => reject(new Error("aura-site printed no URL within 20 s")), 20000);
  });
  return { child, url };
}

function publish(brokerPort, topic, body, { retain = false } = {}) {
  execFileSync(mosquittoPub, ["-h", "127.0.0.1", "-p", String(brokerPort), "-u", "cells", "-P", "cells-secret",
                              "-q", "1", ...(retain ? ["-r"] : []), "-t", topic, "-m", JSON.stringify(body)]);
}

const status = (cell, state, decisions) =>
  ({ cell, state, t: 12.5, frames: 125, decisions, last_decision: "EXECUTE_ACTION", published: 20, publish_dropped: 0 });
const decision = (cell, action, t) =>
  ({ cell, t, cycle: 40, decision: "EXECUTE_ACTION", action, target: null, confidence: 0.9, trace: [] });

let failures = 0;
async function step(name, fn) {
  const t0 = Date.now();
  try {
    await fn();
    console.log(`ok   ${name} (${Date.now() - t0} ms)`);
  } catch (e) {
    failures++;
    console.log(`FAIL ${name}: ${e.message.split("\n")[0]}`);
  }
}

const card = (cell) => `section.cell[data-cell="${cell}"]`;
let broker, site, browser;
const profile = fs.mkdtempSync(path.join(os.tmpdir(), "aura-e2e-site-chromium-"));
try {
  broker = await startBroker();
  site = startSite(broker.port);
  const url = await site.url;
  // Decisions are not retained: publish once the site follows the topics.
  for (let i = 0; !(await (await fetch(`${url}api/cells`)).json()).broker.connected; ++i) {
    if (i > 400) throw new Error("aura-site did not connect to the broker within 20 s");
    await new Promise((r) => setTimeout(r, 50));
  }
  publish(broker.port, "aura/cell_a/status", status("cell_a", "running", 1), { retain: true });
  publish(broker.port, "aura/cell_a/decisions", decision("cell_a", "bring_resin", 3.0));
  publish(broker.port, "aura/cell_b/status", { ...status("cell_b", "finished", 0), stopped_by: "terminal" }, { retain: true });

  browser = await playwright.chromium.launchPersistentContext(profile, {
    executablePath: chromium,
    headless: true,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync"],
    viewport: { width: 1200, height: 700 },
  });
  const page = browser.pages()[0] || (await browser.newPage());
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  page.on("requestfailed", (r) => { if (!r.url().startsWith(url)) pageErrors.push("request left the site: " + r.url()); });
  page.setDefaultTimeout(timeoutMs);
  await page.goto(url);

  await step("two cell cards, in name order, with their states, colours, last decision and count", async () => {
    await page.waitForSelector(`${card("cell_a")}[data-state="running"]`);
    await page.waitForSelector(`${card("cell_b")}[data-state="finished"]`);
    await page.waitForFunction((sel) => document.querySelector(sel)?.textContent.includes("bring_resin"),
                               `${card("cell_a")} .last-decision`);
    const names = await page.$$eval("section.cell .name", (nodes) => nodes.map((n) => n.textContent));
    if (names.join(",") !== "cell_a,cell_b") throw new Error(`cards ${names}`);
    const a = await page.textContent(`${card("cell_a")} .state`);
    const b = await page.textContent(`${card("cell_b")} .state`);
    if (a !== "running" || b !== "finished") throw new Error(`states shown: ${a}, ${b}`);
    const count = await page.textContent(`${card("cell_a")} .decisions`);
    if (!count.startsWith("1")) throw new Error(`cell_a decisions "${count}"`);
    const run = await page.textContent(`${card("cell_b")} .run`);
    if (!run.includes("stopped by terminal")) throw new Error(`cell_b run "${run}"`);
    const colour = (sel) => page.$eval(sel, (n) => getComputedStyle(n).backgroundColor);
    const [ca, cb] = [await colour(`${card("cell_a")} .state`), await colour(`${card("cell_b")} .state`)];
    if (ca === cb) throw new Error(`running and finished share the colour ${ca}`);
    const broker = await page.getAttribute("#broker", "data-connected");
    if (broker !== "true") throw new Error(`broker badge says connected=${broker}`);
  });

  await step("new messages change the page without a reload", async () => {
    publish(broker.port, "aura/cell_b/status", { cell: "cell_b", state: "offline" }, { retain: true });
    publish(broker.port, "aura/cell_a/decisions", decision("cell_a", "bring_roller", 9.0));
    await page.waitForSelector(`${card("cell_b")}[data-state="offline"]`);
    await page.waitForFunction((sel) => document.querySelector(sel)?.textContent.includes("bring_roller"),
                               `${card("cell_a")} .last-decision`);
    const b = await page.textContent(`${card("cell_b")} .state`);
    if (b !== "offline") throw new Error(`cell_b shows "${b}"`);
    const count = await page.textContent(`${card("cell_a")} .decisions`);
    if (!count.startsWith("2")) throw new Error(`cell_a decisions "${count}" after the second decision`);
  });

  await step("nothing failed on the page and nothing loaded from elsewhere", async () => {
    if (pageErrors.length) throw new Error(pageErrors.join("; "));
  });
  const shot = path.join(outDir, "site.png");
  await page.screenshot({ path: shot, fullPage: true });
  console.log(`screenshot: ${shot}`);
} catch (e) {
  failures++;
  console.log(`FAIL ${e.message}`);
} finally {
  if (browser) await browser.close();
  fs.rmSync(profile, { recursive: true, force: true });
  if (site && site.child.exitCode === null) {
    const code = await new Promise((resolve) => {
      site.child.on("exit", (c, signal) => resolve(c ?? signal));
      site.child.kill("SIGTERM");
      setTimeout(() => site.child.kill("SIGKILL"), 10000);
    });
    if (code !== 0) {
      failures++;
      console.log(`FAIL aura-site exited with ${code} after SIGTERM, expected 0 (see ${outDir}/aura-site.log)`);
    }
  }
  if (broker) broker.child.kill("SIGKILL");
}

console.log(failures ? `${failures} check(s) failed` : "all checks passed");
process.exit(failures ? 1 : 0);

// End to end: aura-host serves --http and Debian's headless Chromium, driven by
// playwright-core, uses the dashboard the host serves. Two runs of tasks/hand_layup:
// A. live on a generated pattern (nothing happens by itself, so every change is ours):
//   0. the page cannot be framed (CSP, X-Frame-Options), keeps the token in sessionStorage
//      (not localStorage) and reads through the HttpOnly read-session cookie;
//   1. the DAG shows every step with its state, and advances when a skill's effects
//      complete a step (return_resin_to_storage completes "return_resin_bottle");
//   2. a decision appears in the log with its trace (an utterance fires a reactive rule);
//   3. a manual skill trigger (the Run button) the gates refuse says why; forced, it reaches the simulated robot;
//   4. the Stop button halts it; a wrong token is refused;
//   5. the robot control panel (External Control API) drives the simulated arm: a move is
//      refused while the Stop is latched, Recover releases it, Move reaches the named
//      position (joints and TCP change), Close / Open move the gripper, Teach saves the pose
//      under a name (a duplicate is refused) and a move to the taught name comes back to it.
//   6. the teleoperation panel: Take the arm switches the mode, holding the deadman button
//      with W held moves the flange along +x, letting go of the deadman stops the arm at
//      once (the TCP stays put), G closes and opens the gripper, a label opens and closes,
//      Give it back ends it.
//   The pattern run uses a copy of the task folder, so teach-in writes there.
// B. the default source, the workspace twin (a simulated operator doing the task, 4x real
//   time): the DAG advances by itself, the engine's own decision appears with its trace,
//   and the robot carries it out.
// S. the robot's speech: a pattern run whose idle_check rule asks every 2 s, its voice
//   written as WAV: each question shows in the speech panel with a play control whose audio
//   the browser decodes (a duration > 0) from GET /api/speech/<id>.wav.
// C. (with FAKE_UR) the prog executor on the fake UR controller, a process of its own: a
//   protective stop raised mid-motion shows on the dashboard, the Recover button is refused
//   within the controller's unlock delay and clears the stop after it, and the skill then
//   runs to the end (its DAG step completes).
// Screenshots go to OUT_DIR/dashboard.png, OUT_DIR/dashboard-twin.png, OUT_DIR/dashboard-ur.png.
//
// usage: node dashboard.test.mjs AURA_HOST TASK_DIR OUT_DIR [FAKE_UR]
// Exit 0 pass, 1 fail, 77 skipped (no Chromium at /usr/bin/chromium or $AURA_CHROMIUM).
import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { createRequire } from "node:module";

const [auraHost, taskDir, outDir, fakeUr] = process.argv.slice(2);
if (!auraHost || !taskDir || !outDir) {
  console.error("usage: node dashboard.test.mjs AURA_HOST TASK_DIR OUT_DIR");
  process.exit(2);
}
const chromium = process.env.AURA_CHROMIUM || "/usr/bin/chromium";
if (!fs.existsSync(chromium)) {
  console.log(`SKIP: no Chromium at ${chromium} (scripts/setup.sh installs Debian's chromium)`);
  process.exit(77);
}
const require = createRequire(import.meta.url);
let playwright;
try {
  playwright = require("playwright-core");
} catch {
  console.error("FAIL: playwright-core is not installed; run `npm ci` in tests/e2e/dashboard (scripts/setup.sh does)");
  process.exit(1);
}

fs.mkdirSync(outDir, { recursive: true });
const token = "e2e-" + Math.random().toString(16).slice(2).padEnd(20, "0");
const timeoutMs = 20000;

// A copy of the task (without its recorded episodes) for the pattern run's teach-in.
const patternTask = path.join(outDir, "task-pattern");
fs.rmSync(patternTask, { recursive: true, force: true });
fs.cpSync(taskDir, patternTask, { recursive: true, filter: (src) => path.basename(src) !== "episodes" });
const namedJoints = (name) => JSON.parse(fs.readFileSync(path.join(patternTask, "named_positions.json"), "utf8")).positions[name].joints;

const patternArgs = ["--source", "pattern:320x240@15:300", "--live", "--mode", "bt-only",
  "--set", "workflow_config.monitors.perception.enabled=false",
  // a fast simulated arm, so a whole program runs in a few seconds
  "--set", "workflow_config.skill_executors.prog.config.joint_velocity=3.1",
  "--set", "workflow_config.skill_executors.prog.config.joint_acceleration=30",
  "--set", "workflow_config.skill_executors.prog.config.linear_velocity=1.0",
  "--set", "workflow_config.skill_executors.prog.config.gripper_stroke_time_s=0.1"];

function startHost(name, extra, task = taskDir) {
  const args = ["--task", task, ...extra,
                "--http", "127.0.0.1:0", "--http-token-env", "AURA_E2E_TOKEN", "--log-level", "warn"];
  const child = spawn(auraHost, args, { env: { ...process.env, AURA_E2E_TOKEN: token }, stdio: ["ignore", "pipe", "pipe"] });
  const log = fs.createWriteStream(path.join(outDir, `aura-host-${name}.log`));
  child.stdout.pipe(log);
  child.stderr.pipe(log);
  const url = new Promise((resolve, reject) => {
    let text = "";
    child.stdout.on("data", (chunk) => {
      text += chunk;
      const m = text.match(/api:\s+(http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve(m[1]);
    });
    child.on("exit", (code) => reject(new Error(`aura-host exited (${code}) before serving; see ${outDir}/aura-host-${name}.log`)));
    setTimeout(() => reject(new Error("aura-host printed no API address within 30 s")), 30000);
  });
  return { child, url };
}

function stopHost(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null || child.signalCode !== null) return resolve(child.exitCode ?? child.signalCode);
    child.on("exit", (code) => resolve(code));
    child.kill("SIGINT");
    setTimeout(() => child.kill("SIGKILL"), 10000);
  });
}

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

// Runs one aura-host with `extra` arguments, opens the dashboard in a fresh browser
// profile, runs `checks(page)` and saves a screenshot; the host must exit 0 on SIGINT.
async function scenario(name, extra, checks, task = taskDir) {
  console.log(`-- ${name}`);
  const { child, url: urlPromise } = startHost(name, extra, task);
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "aura-e2e-chromium-"));
  let browser;
  try {
    const url = await urlPromise;
    // A fresh profile directory (playwright passes it as --user-data-dir).
    browser = await playwright.chromium.launchPersistentContext(profile, {
      executablePath: chromium,
      headless: true,
      args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync"],
      viewport: { width: 1400, height: 1300 },
    });
    const page = browser.pages()[0] || (await browser.newPage());
    const pageErrors = [];
    page.on("pageerror", (e) => pageErrors.push(String(e)));
    page.on("requestfailed", (r) => { if (!r.url().startsWith(url)) pageErrors.push("request left the host: " + r.url()); });
    page.setDefaultTimeout(timeoutMs);
    await page.goto(`${url}#token=${token}`);
    await step("the dashboard connects and shows the run", async () => {
      await page.waitForSelector('#run-state[data-state="running"]');
      const task = await page.textContent("#task-name");
      if (task !== "hand_layup") throw new Error(`task name "${task}"`);
    });
    await checks(page);
    await step("nothing failed on the page and nothing loaded from elsewhere", async () => {
      if (pageErrors.length) throw new Error(pageErrors.join("; "));
    });
    const shot = path.join(outDir, name === "pattern" ? "dashboard.png" : `dashboard-${name}.png`);
    await page.screenshot({ path: shot, fullPage: true });
    console.log(`screenshot: ${shot}`);
  } catch (e) {
    failures++;
    console.log(`FAIL ${e.message}`);
  } finally {
    if (browser) await browser.close();
    const code = await stopHost(child);
    fs.rmSync(profile, { recursive: true, force: true });
    // 130 = 128 + SIGINT: an interrupted run says so (0 when the run had ended before it).
    if (code !== 130 && code !== 0) {
      failures++;
      console.log(`FAIL aura-host exited with ${code} after SIGINT, expected 130 (see ${outDir}/aura-host-${name}.log)`);
    }
  }
}

await scenario("pattern", patternArgs, async (page) => {
  await step("the dashboard cannot be framed; the token stays in this tab; reads go by an HttpOnly cookie", async () => {
    const seen = await page.evaluate(async () => {
      const page = await fetch("/", { cache: "no-store" });
      const state = await fetch("/api/state", { cache: "no-store" });  // no header: the read-session cookie
      return { csp: page.headers.get("content-security-policy"), xfo: page.headers.get("x-frame-options"),
               session: sessionStorage.getItem("aura-token"), local: localStorage.getItem("aura-token"),
               cookie: document.cookie, state: state.status };
    });
    if (seen.csp !== "frame-ancestors 'none'" || seen.xfo !== "DENY") throw new Error(`framing headers ${seen.csp} / ${seen.xfo}`);
    if (seen.session !== token || seen.local !== null) throw new Error(`token in sessionStorage ${seen.session}, localStorage ${seen.local}`);
    if (seen.cookie.includes("aura_read")) throw new Error("the read-session cookie is visible to script");
    if (seen.state !== 200) throw new Error(`GET /api/state with the cookie: HTTP ${seen.state}`);
  });

  await step("the DAG shows every step with its state", async () => {
    await page.waitForSelector('#dag .node[data-step="return_resin_bottle"]');
    const states = await page.$$eval("#dag .node", (nodes) => nodes.map((n) => n.dataset.status));
    if (states.length < 5) throw new Error(`only ${states.length} steps drawn`);
    if (!states.every((s) => ["pending", "in_progress", "completed"].includes(s))) throw new Error(`states ${states}`);
    const status = await page.getAttribute('#dag .node[data-step="return_resin_bottle"]', "data-status");
    if (status !== "pending") throw new Error(`return_resin_bottle is ${status} before the skill ran`);
  });

  await step("a manual trigger the engine's gates refuse says why, and starts nothing", async () => {
    await page.click('#skills button[data-skill="return_resin_to_storage"]');
    await page.waitForFunction(() => /^refused: .*trigger consolidate_laminate/.test(document.querySelector("#message").textContent));
    const status = await page.getAttribute("#robot-status", "data-status");
    if (status !== "idle") throw new Error(`robot is ${status} after a refused trigger`);
  });

  await step("a forced manual trigger reaches the robot, and the DAG advances when its effects land", async () => {
    await page.fill("#force-reason", "e2e: return the resin early");
    await page.click('#skills button[data-skill="return_resin_to_storage"]');
    await page.fill("#force-reason", "");
    await page.waitForSelector('#robot-status[data-status="busy"]');
    await page.waitForFunction(() => document.querySelector("#robot-skill").textContent === "return_resin_to_storage");
    await page.waitForSelector('#robot-status[data-status="idle"]', { timeout: 60000 });
    await page.waitForSelector('#dag .node[data-step="return_resin_bottle"][data-status="completed"]');
  });

  await step("an utterance fires a rule: the decision appears with its trace", async () => {
    await page.fill("#utterance", "please bring the roller");
    await page.click('#utterance-form button[type="submit"]');
    await page.waitForFunction(() =>
      [...document.querySelectorAll("#decisions .decision")].some((d) => d.textContent.includes("move_roller_to_workplace") &&
        !d.textContent.includes("(operator)")));
    const item = page.locator("#decisions .decision", { hasText: "move_roller_to_workplace" }).filter({ hasNotText: "(operator)" }).first();
    await item.locator("summary").click();
    const trace = await item.locator(".trace li").allTextContents();
    if (trace.length === 0 || trace.join(" ").trim() === "") throw new Error("the decision has no trace");
  });

  await step("the decided skill runs on the robot", async () => {
    await page.waitForFunction(() => document.querySelector("#robot-skill").textContent === "move_roller_to_workplace");
    await page.waitForSelector('#robot-status[data-status="busy"]');
  });

  await step("Stop halts the robot", async () => {
    await page.click("#stop");
    await page.waitForSelector('#robot-status[data-status="idle"]');
    await page.waitForFunction(() => /stopped 'move_roller_to_workplace'/.test(document.querySelector("#message").textContent));
    await page.waitForSelector('#timeline rect.pred[data-skill="move_roller_to_workplace"][data-state="cancelled"]');
  });

  await step("a mutation with a wrong token is refused and said so", async () => {
    await page.fill("#token", "wrong-token");
    await page.dispatchEvent("#token", "change");
    await page.click('#skills button[data-skill="move_roller_to_workplace"]');
    await page.waitForFunction(() => document.querySelector("#message").textContent.startsWith("unauthorized"));
    const status = await page.getAttribute("#robot-status", "data-status");
    if (status !== "idle") throw new Error(`robot is ${status} after a refused trigger`);
  });

  await step("the camera shows the current frame; monitors and objects are listed", async () => {
    await page.waitForFunction(() => document.querySelector("#frame").naturalWidth === 320);
    await page.waitForSelector('#monitors tr[data-monitor="perception"]');
    await page.waitForSelector('#objects tr[data-object="resin_bottle"]');
  });

  await robotControl(page);
  await teleopPanel(page);
}, patternTask);

// The teleoperation panel against the simulated arm (the pattern run, after robotControl).
async function teleopPanel(page) {
  const tcp = () => page.$eval("#robot-tcp", (e) => (e.dataset.position ? JSON.parse(e.dataset.position) : null));
  await step("Take the arm switches the controller to teleoperation", async () => {
    await page.click("#teleop-start");
    await page.waitForSelector('#teleop-mode[data-mode="teleop"]');
  });

  await step("holding the deadman with W held moves the flange along +x; letting go stops the arm at once", async () => {
    const before = await tcp();
    const box = await page.locator("#teleop-deadman").boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.keyboard.down("w");
    await page.waitForTimeout(1200);
    await page.mouse.up();  // the deadman first, while W still asks for motion
    await page.keyboard.up("w");
    await page.waitForFunction(() => document.querySelector("#teleop-stop").textContent === "deadman released");
    await page.waitForTimeout(400);
    const a = await tcp();
    await page.waitForTimeout(500);
    const b = await tcp();
    const dx = a[0] - before[0];
    if (!(dx > 0.02 && dx < 0.08)) throw new Error(`the flange moved ${dx} m along x for 1.2 s at 0.05 m/s`);
    if (Math.abs(a[1] - before[1]) > 0.01 || Math.abs(a[2] - before[2]) > 0.01)
      throw new Error(`the flange left the x axis: ${JSON.stringify(before)} -> ${JSON.stringify(a)}`);
    if (b.some((v, i) => Math.abs(v - a[i]) > 1e-6)) throw new Error(`the arm moved after the release: ${a} -> ${b}`);
  });

  await step("G with the deadman held closes the gripper, and again opens it", async () => {
    const box = await page.locator("#teleop-deadman").boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.keyboard.press("g");
    await page.waitForFunction(() => Number(document.querySelector("#robot-gripper").dataset.gripper) > 0.99);
    await page.keyboard.press("g");
    await page.waitForFunction(() => Number(document.querySelector("#robot-gripper").dataset.gripper) < 0.01);
    await page.mouse.up();
  });

  await step("a label opens and closes an intervention; Give it back ends teleoperation", async () => {
    await page.selectOption("#teleop-skill", "move_resin_to_workplace");
    await page.click("#label-start");
    await page.waitForFunction(() => document.querySelector("#teleop-label").dataset.skill === "move_resin_to_workplace");
    await page.click("#label-end");
    await page.waitForFunction(() => /\(1 labeled\)/.test(document.querySelector("#teleop-label").textContent));
    await page.click("#teleop-end");
    await page.waitForSelector('#teleop-mode[data-mode="program"]');
  });
}

// The robot control panel against the simulated arm (the pattern run; Stop was pressed last).
async function robotControl(page) {
  const joints = () => page.$eval("#robot-joints", (e) => e.dataset.joints ? JSON.parse(e.dataset.joints) : null);
  const near = (a, b) => Array.isArray(a) && a.every((q, i) => Math.abs(q - b[i]) < 1e-3);
  const arrives = (target) => page.waitForFunction((t) => {
    const j = document.querySelector("#robot-joints").dataset.joints;
    return j && JSON.parse(j).every((q, i) => Math.abs(q - t[i]) < 1e-3) &&
      document.querySelector("#robot-status").dataset.status === "idle";
  }, target);
  const message = (re) => page.waitForFunction((src) => new RegExp(src).test(document.querySelector("#message").textContent), re.source);

  await step("the robot panel reads the arm: joints, TCP, gripper and the named positions", async () => {
    await page.fill("#token", token);  // the previous step left a wrong one
    await page.dispatchEvent("#token", "change");
    await page.waitForSelector('#position-select option[value="mold_above"]', { state: "attached" });
    const q = await joints();
    if (!Array.isArray(q) || q.length !== 6) throw new Error(`joints ${JSON.stringify(q)}`);
    if (!/^xyz /.test(await page.textContent("#robot-tcp"))) throw new Error("no TCP pose shown");
  });

  await step("Move is refused while the Stop is latched; Recover releases it; Move reaches the named position", async () => {
    const target = namedJoints("mold_above");
    const before = await joints();
    if (near(before, target)) throw new Error("the arm is already at mold_above");
    const tcpBefore = await page.textContent("#robot-tcp");
    await page.selectOption("#position-select", "mold_above");
    await page.click("#move-position");
    await message(/^stop_latched: .*POST \/api\/robot\/recover/);
    await page.click("#recover");
    await message(/nothing to clear/);
    await page.click("#move-position");
    await message(/^started operator:move_to_position\(mold_above\)/);
    await arrives(target);
    if ((await page.textContent("#robot-tcp")) === tcpBefore) throw new Error("the TCP pose did not change");
  });

  await step("Close and Open move the gripper", async () => {
    await page.click("#gripper-close");
    await page.waitForFunction(() => Number(document.querySelector("#robot-gripper").dataset.gripper) > 0.99);
    await page.waitForSelector('#robot-status[data-status="idle"]');
    await page.click("#gripper-open");
    await page.waitForFunction(() => Number(document.querySelector("#robot-gripper").dataset.gripper) < 0.01);
    await page.waitForSelector('#robot-status[data-status="idle"]');
  });

  await step("Teach saves the pose under a name, refuses a duplicate, and a move to the taught name comes back", async () => {
    const taughtAt = await joints();
    await page.fill("#teach-name", "e2e_taught");
    await page.click("#teach");
    await message(/^taught 'e2e_taught'/);
    if (!near(namedJoints("e2e_taught"), taughtAt)) throw new Error("named_positions.json does not hold the taught joints");
    await page.waitForSelector('#position-select option[value="e2e_taught"]', { state: "attached" });
    await page.click("#teach");
    await message(/^duplicate_position: /);
    await page.selectOption("#position-select", "home");
    await page.click("#move-position");
    await arrives(namedJoints("home"));
    await page.selectOption("#position-select", "e2e_taught");
    await page.click("#move-position");
    await arrives(taughtAt);
  });
}

const completed = (page) => page.$$eval('#dag .node[data-status="completed"]', (nodes) => nodes.length);

await scenario("twin", [], async (page) => {
  await step("the DAG advances as the simulated operator works", async () => {
    await page.waitForSelector("#dag .node");
    const before = await completed(page);
    await page.waitForFunction((n) => document.querySelectorAll('#dag .node[data-status="completed"]').length >= n + 2,
                               before, { timeout: 90000 });  // slower under ASan
  });

  await step("the engine's own decision appears with its trace", async () => {
    await page.waitForFunction(() => [...document.querySelectorAll('#decisions .decision[data-type="EXECUTE_ACTION"]')]
      .some((d) => !d.textContent.includes("(operator)")));
    const item = page.locator('#decisions .decision[data-type="EXECUTE_ACTION"]').filter({ hasNotText: "(operator)" }).last();
    await item.locator("summary").click();
    const trace = await item.locator(".trace li").allTextContents();
    if (!trace.some((line) => line.startsWith("auto:") && line.includes("✓")))
      throw new Error(`no satisfied auto-dispatch leaf in the trace: ${trace.join(" | ")}`);
  });

  await step("the robot carries the decision out", async () => {
    await page.waitForSelector('#timeline rect.pred[data-skill="move_resin_to_workplace"]');
  });

  await step("the camera shows the twin's rendered frame", async () => {
    await page.waitForFunction(() => document.querySelector("#frame").naturalWidth > 0);
  });
});

await scenario("speech", ["--source", "pattern:320x240@15:300", "--live", "--mode", "bt-only",
  "--set", "workflow_config.monitors.perception.enabled=false",
  "--set", 'workflow_config.voice={"output": "wav"}', "--set", "reactive_rules.idle_check.every_s=2",
  "--out", path.join(outDir, "speech-run")], async (page) => {
  await step("the robot's question shows in the speech panel, and its audio plays in the browser", async () => {
    await page.waitForSelector('#speech li[data-kind="question"] audio');
    const text = await page.textContent('#speech li[data-kind="question"] .text');
    if (!text.includes("Do you need anything for the next step?")) throw new Error(`speech panel says "${text}"`);
    await page.waitForFunction(() => {
      const audio = document.querySelector('#speech li[data-kind="question"] audio');
      return audio && audio.readyState >= 1 && audio.duration > 0.5;  // decoded: the sentence lasts over a second
    });
    const wav = await page.evaluate(async () => {
      const src = document.querySelector('#speech li[data-kind="question"] audio').getAttribute("src");
      const r = await fetch(src);
      const bytes = new Uint8Array(await r.arrayBuffer());
      return { status: r.status, type: r.headers.get("content-type"), riff: String.fromCharCode(...bytes.slice(0, 4)),
               size: bytes.length };
    });
    if (wav.status !== 200 || wav.type !== "audio/wav" || wav.riff !== "RIFF" || wav.size < 20000)
      throw new Error(`GET the clip: ${JSON.stringify(wav)}`);
  });
});

// The fake controller as a child process: its first stdout line names its ports; each
// command written to its stdin is answered by one line.
function startFakeUr() {
  const child = spawn(fakeUr, ["--unlock-delay", "3"], { stdio: ["pipe", "pipe", "inherit"] });
  const lines = [];
  const waiters = [];
  let text = "";
  child.stdout.on("data", (chunk) => {
    text += chunk;
    for (let nl; (nl = text.indexOf("\n")) >= 0; text = text.slice(nl + 1)) {
      const line = text.slice(0, nl);
      if (waiters.length) waiters.shift()(line); else lines.push(line);
    }
  });
  const next = () => new Promise((resolve, reject) => {
    if (lines.length) return resolve(lines.shift());
    waiters.push(resolve);
    setTimeout(() => reject(new Error("the fake controller did not answer within 60 s")), 60000);
  });
  const send = (command) => { child.stdin.write(command + "\n"); return next(); };
  return { child, ports: next().then(JSON.parse), send };
}

if (fakeUr) {
  const fake = startFakeUr();
  try {
    const ports = await fake.ports;
    const backend = { ur: { ...ports, rtde_frequency: 125, reconnect_interval_s: 0.1 } };
    const urArgs = ["--source", "pattern:320x240@15:300", "--live", "--mode", "bt-only",
      "--set", "workflow_config.monitors.perception.enabled=false",
      "--set", "workflow_config.skill_executors.prog.config.live_thread=true",
      "--set", "workflow_config.skill_executors.prog.config.backend=" + JSON.stringify(backend),
      "--set", "workflow_config.skill_executors.prog.config.joint_velocity=3.1",
      "--set", "workflow_config.skill_executors.prog.config.joint_acceleration=30",
      "--set", "workflow_config.skill_executors.prog.config.linear_velocity=1.0"];
    await scenario("ur", urArgs, async (page) => {
      await step("a protective stop mid-motion ends the run and shows on the dashboard", async () => {
        await page.waitForSelector('#robot-safety[data-mode="NORMAL"]');
        await page.fill("#force-reason", "e2e: move mid-task for the stop");  // past the engine's gates
        await page.click('#skills button[data-skill="return_resin_to_storage"]');
        await page.waitForSelector('#robot-status[data-status="busy"]');
        const answer = await fake.send("protective_stop_when_moving");
        if (answer !== "ok protective_stop_when_moving") throw new Error(answer);
        await page.waitForSelector('#robot-safety[data-mode="PROTECTIVE_STOP"]');
        await page.waitForSelector('#robot-status[data-status="idle"]');
        await page.waitForSelector('#timeline rect.pred[data-skill="return_resin_to_storage"][data-state="failed"]');
      });
      await step("Recover is refused within the controller's unlock delay, and says why", async () => {
        await page.click("#recover");
        await page.waitForFunction(() => /^recovery_refused: .*Cannot unlock protective stop/.test(
          document.querySelector("#message").textContent));
        const status = JSON.parse(await fake.send("status"));
        if (status.safety_mode !== 3) throw new Error(`safety mode ${status.safety_mode} after a refused recovery`);
      });
      await step("Recover clears the stop after it; the skill then runs to the end", async () => {
        await page.waitForTimeout(3100);  // past the unlock delay (the first click came well within it)
        await page.click("#recover");
        await page.waitForFunction(() => /cleared: the controller reports safety mode NORMAL/.test(
          document.querySelector("#message").textContent));
        await page.waitForSelector('#robot-safety[data-mode="NORMAL"]');
        await page.click('#skills button[data-skill="return_resin_to_storage"]');
        await page.waitForSelector('#robot-status[data-status="busy"]');
        await page.waitForSelector('#robot-status[data-status="idle"]', { timeout: 60000 });
        await page.waitForSelector('#dag .node[data-step="return_resin_bottle"][data-status="completed"]');
      });
    });
  } catch (e) {
    failures++;
    console.log(`FAIL fake controller: ${e.message}`);
  } finally {
    fake.child.stdin.end();
  }
}

console.log(failures ? `${failures} check(s) failed` : "all checks passed");
process.exit(failures ? 1 : 0);

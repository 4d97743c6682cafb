// The AURA dashboard: reads the REST API, follows /api/events (Server-Sent Events) and
// renders each panel. No framework, nothing loaded from elsewhere.
"use strict";

const $ = (sel) => document.querySelector(sel);
const SVG = "http://www.w3.org/2000/svg";
const state = { dag: null, steps: {}, cursor: 0, frame: null, frameLoading: false, last: {}, skills: [] };

// ---- the token: from #token=... (kept out of server logs), else the one typed earlier ----
// Kept in sessionStorage (this tab only, gone when it closes), not localStorage. Reads go
// by the HttpOnly read-session cookie POST /api/session sets (the event stream and the
// frame <img> cannot send a header); mutations send the token itself.
(function initToken() {
  const match = location.hash.match(/token=([^&]+)/);
  if (match) {
    sessionStorage.setItem("aura-token", decodeURIComponent(match[1]));
    history.replaceState(null, "", location.pathname + location.search);
  }
  $("#token").value = sessionStorage.getItem("aura-token") || "";
  $("#token").addEventListener("change", (e) => {
    sessionStorage.setItem("aura-token", e.target.value.trim());
    openSession();
  });
})();

function authHeaders() {
  const token = $("#token").value.trim();
  return token ? { Authorization: "Bearer " + token } : {};
}

// The read-session cookie; false when the token is missing or wrong.
async function openSession() {
  try {
    const r = await fetch("/api/session", { method: "POST", headers: authHeaders() });
    return r.ok;
  } catch (e) {
    return false;
  }
}

function say(text, isError) {
  const m = $("#message");
  m.textContent = text;
  m.className = isError ? "error" : "";
}

async function getJson(path) {
  const r = await fetch(path, { cache: "no-store", headers: authHeaders() });
  if (!r.ok) throw new Error(path + ": HTTP " + r.status);
  return r.json();
}

async function act(path, body) {
  const headers = authHeaders();
  const init = { method: "POST", headers };
  if (body !== undefined) {
    headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  try {
    const r = await fetch(path, init);
    const answer = await r.json();
    if (r.ok) say(answer.message || "ok");
    else say(answer.error.code + ": " + answer.error.message, true);
    return answer;
  } catch (e) {
    say(String(e), true);
  }
}

function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
function svg(tag, attrs, text) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
const fmt = (x, digits = 1) => (typeof x === "number" ? x.toFixed(digits) : "—");

// Calls fn at most every `ms` (the last call wins).
function throttle(fn, ms) {
  let due = 0, timer = null;
  return () => {
    const wait = Math.max(0, due - Date.now());
    if (timer) return;
    timer = setTimeout(() => { timer = null; due = Date.now() + ms; fn(); }, wait);
  };
}

// ---- DAG: columns by longest path from the start, as in the paper's figures -------------
function layoutDag(dag) {
  const byId = new Map(dag.nodes.map((n) => [n.id, n]));
  const depth = new Map();
  const depthOf = (id, seen = new Set()) => {
    if (depth.has(id)) return depth.get(id);
    if (seen.has(id)) return 0;
    seen.add(id);
    const deps = (byId.get(id)?.depends_on || []).filter((d) => byId.has(d));
    const d = deps.length ? 1 + Math.max(...deps.map((x) => depthOf(x, seen))) : 0;
    depth.set(id, d);
    return d;
  };
  const columns = [];
  for (const n of dag.nodes) (columns[depthOf(n.id)] ||= []).push(n);
  // A long chain wraps into bands of as many columns as the panel has room for.
  const W = 150, H = 36, GX = 40, GY = 14, TOP = 10, BAND_GAP = 26;
  const perBand = Math.max(3, Math.floor((($("#dag").clientWidth || 1200) - 20) / (W + GX)));
  const rows = Math.max(...columns.map((c) => c.length));
  const bandHeight = rows * (H + GY) + BAND_GAP;
  const pos = new Map();
  columns.forEach((col, c) => col.forEach((n, r) => pos.set(n.id, {
    x: 10 + (c % perBand) * (W + GX), y: TOP + Math.floor(c / perBand) * bandHeight + r * (H + GY) })));
  const bands = Math.ceil(columns.length / perBand);
  return { pos, W, H, width: 20 + Math.min(columns.length, perBand) * (W + GX), height: TOP + bands * bandHeight };
}

function renderDag() {
  const dag = state.dag;
  if (!dag) return;
  const { pos, W, H, width, height } = layoutDag(dag);
  const root = svg("svg", { width, height, viewBox: `0 0 ${width} ${height}` });
  const defs = svg("defs");
  const marker = svg("marker", { id: "arrow", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 6, markerHeight: 6, orient: "auto" });
  marker.appendChild(svg("path", { d: "M0,0 L10,5 L0,10 z", fill: "#8c95a3" }));
  defs.appendChild(marker);
  root.appendChild(defs);
  for (const n of dag.nodes) {
    for (const d of n.depends_on || []) {
      const a = pos.get(d), b = pos.get(n.id);
      if (!a || !b) continue;
      let line;
      if (b.x > a.x) {  // same band: left to right
        const x1 = a.x + W, y1 = a.y + H / 2, x2 = b.x, y2 = b.y + H / 2, mx = (x1 + x2) / 2;
        line = `M${x1},${y1} C${mx},${y1} ${mx},${y2} ${x2},${y2}`;
      } else {  // into the next band: down from the bottom, into the top
        const x1 = a.x + W / 2, y1 = a.y + H, x2 = b.x + W / 2, y2 = b.y, my = (y1 + y2) / 2;
        line = `M${x1},${y1} C${x1},${my} ${x2},${my} ${x2},${y2}`;
      }
      root.appendChild(svg("path", { class: "edge", d: line }));
    }
  }
  for (const n of dag.nodes) {
    const p = pos.get(n.id);
    const status = state.steps[n.id] || n.status || "pending";
    const g = svg("g", { class: "node", "data-step": n.id, "data-status": status, transform: `translate(${p.x},${p.y})` });
    g.appendChild(svg("title", {}, `${n.id} (${status})\n${n.description || ""}\nphase: ${n.phase || "—"}, assignee: ${n.assignee || "—"}`));
    g.appendChild(svg("rect", { width: W, height: H }));
    const label = n.id.length > 24 ? n.id.slice(0, 23) + "…" : n.id;
    g.appendChild(svg("text", { x: 6, y: 15 }, label));
    g.appendChild(svg("text", { x: 6, y: 29, class: "phase" }, n.phase || ""));
    root.appendChild(g);
  }
  $("#dag").replaceChildren(root);
  const counts = { pending: 0, in_progress: 0, completed: 0 };
  for (const n of dag.nodes) counts[state.steps[n.id] || "pending"]++;
  $("#dag-counts").textContent = `${counts.completed}/${dag.nodes.length} completed, ${counts.in_progress} in progress`;
}

// ---- camera with the perception overlays ------------------------------------------------
// Boxes of every object and region under an "x-*" extension (e.g. x-perception). The world
// model merges extensions key-wise, so snapshot.extensions holds each monitor's latest
// entry of every object and region (a monitor's last patch may carry only what changed).
function overlayBoxes(snapshot) {
  const boxes = [];
  for (const [key, ext] of Object.entries(snapshot.extensions || {})) {
    if (!key.startsWith("x-") || typeof ext !== "object" || !ext) continue;
    for (const kind of ["regions", "objects"]) {
      for (const [id, item] of Object.entries(ext[kind] || {})) {
        if (Array.isArray(item?.box) && item.box.length === 4 && item.visible !== false)
          boxes.push({ id, kind, box: item.box, label: `${id}${item.region ? " @ " + item.region : ""}` });
      }
    }
  }
  return boxes;
}

function drawOverlay() {
  const img = $("#frame"), canvas = $("#overlay");
  if (!img.naturalWidth) return;
  canvas.width = img.naturalWidth;
  canvas.height = img.naturalHeight;
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const lw = Math.max(1, canvas.width / 320);
  ctx.lineWidth = lw;
  ctx.font = `${Math.round(10 * lw)}px sans-serif`;
  for (const b of state.boxes || []) {
    const [x, y, w, h] = b.box;
    ctx.strokeStyle = b.kind === "regions" ? "rgba(80,160,255,0.9)" : "rgba(255,200,0,0.95)";
    ctx.strokeRect(x, y, w, h);
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillText(b.label, x + 2, Math.max(10 * lw, y - 3));
  }
}

function refreshFrame(index) {
  if (index === null || index === undefined || state.frameLoading || index === state.frame) return;
  state.frameLoading = true;
  const img = $("#frame");
  img.onload = () => { state.frameLoading = false; state.frame = index; drawOverlay(); };
  img.onerror = () => { state.frameLoading = false; };
  img.src = "/api/frame.jpg?i=" + index;
  $("#frame-info").textContent = "frame " + index;
}

// ---- scene: objects and regions ---------------------------------------------------------
async function refreshState() {
  const s = await getJson("/api/state");
  state.boxes = overlayBoxes(s);
  drawOverlay();
  const rows = Object.entries(s.objects || {}).map(([id, o]) =>
    el("tr", { "data-object": id }, undefined));
  Object.entries(s.objects || {}).forEach(([id, o], i) => {
    rows[i].append(el("td", {}, id), el("td", {}, o.class || ""), el("td", {}, o.location || ""));
  });
  $("#objects tbody").replaceChildren(...rows);
  const regions = Object.entries(s.regions || {}).map(([id, r]) => {
    const inside = Object.entries(s.objects || {}).filter(([, o]) => o.location === id).map(([oid]) => oid);
    return el("li", { "data-region": id }, `${id} (${r.kind || "region"}): ${inside.length ? inside.join(", ") : "empty"}`);
  });
  $("#regions").replaceChildren(...regions);
}

// ---- decisions with their traces -------------------------------------------------------
function decisionItem(d) {
  const li = el("li", { class: "decision", "data-seq": d.seq, "data-type": d.decision });
  const details = el("details");
  const summary = el("summary");
  summary.append(el("span", {}, `t=${fmt(d.t, 2)} `), el("span", { class: "type" }, d.decision),
                 el("span", {}, d.action ? " " + d.action : ""),
                 el("span", { class: "origin" }, d.origin ? ` (${d.origin})` : ""),
                 el("span", { class: "origin" }, typeof d.confidence === "number" ? ` conf ${fmt(d.confidence, 2)}` : ""));
  details.appendChild(summary);
  const trace = el("ul", { class: "trace" });
  const lines = Array.isArray(d.trace) ? d.trace : [d.trace];
  for (const line of lines) trace.appendChild(el("li", {}, typeof line === "string" ? line : JSON.stringify(line)));
  details.appendChild(trace);
  li.appendChild(details);
  return li;
}

async function refreshDecisions() {
  const answer = await getJson("/api/decisions?since=" + state.cursor);
  const list = $("#decisions");
  for (const d of answer.decisions) list.prepend(decisionItem(d));
  while (list.children.length > 300) list.lastChild.remove();
  state.cursor = answer.next;
  $("#decision-count").textContent = answer.next + " so far";
}

// ---- the robot's speech (SPEAK, ASK_HUMAN) with a play control ---------------------------
async function refreshSpeech() {
  const answer = await getJson("/api/speech");
  const list = $("#speech");
  const shown = new Set([...list.children].map((li) => li.dataset.id));
  for (const s of answer.speech) {
    if (shown.has(String(s.id))) continue;
    const li = el("li", { class: "speech", "data-id": s.id, "data-kind": s.kind });
    li.append(el("span", {}, `t=${fmt(s.t, 1)} `), el("span", { class: "type" }, s.kind === "question" ? "asks" : "says"),
              el("span", { class: "text" }, " " + s.text));
    li.appendChild(el("audio", { controls: "", preload: "metadata", src: s.url }));  // read by the session cookie
    list.prepend(li);
  }
  while (list.children.length > 32) list.lastChild.remove();
  $("#speech-count").textContent = answer.total + " so far";
}

// ---- robot, skills, monitors ------------------------------------------------------------
function renderRobot(robot) {
  const status = robot.status || (robot.busy ? "busy" : "idle");
  const s = $("#robot-status");
  s.textContent = status;
  s.dataset.status = status;
  $("#robot-skill").textContent = robot.busy ? robot.skill : "—";
  const report = robot.report || {};
  const safety = $("#robot-safety");  // the controller's modes (UR backend only)
  safety.textContent = report.safety_mode ? `${report.safety_mode} · ${report.robot_mode || "?"}` : "—";
  safety.dataset.mode = report.safety_mode || "";
  $("#robot-program").textContent = robot.busy ? robot.program || robot.skill : "—";
  $("#robot-instruction").textContent = robot.busy && report.instruction
    ? `${report.instruction}${report.line ? " (line " + report.line + ")" : ""}` : "—";
  $("#robot-progress").value = robot.busy && typeof robot.progress === "number" ? robot.progress : 0;
}

async function refreshSkills() {
  const answer = await getJson("/api/skills");
  const rows = answer.skills.map((k) => {
    const tr = el("tr", { "data-skill": k.id });
    const run = el("button", { "data-skill": k.id, title: `POST /api/skills/${k.id}/execute` }, "Run");
    run.addEventListener("click", () => {
      // A reason in the field forces the trigger past the engine's gates (docs/api.md).
      const reason = $("#force-reason").value.trim();
      act(`/api/skills/${encodeURIComponent(k.id)}/execute`, reason ? { force: true, reason } : undefined);
    });
    tr.append(el("td", { title: k.description || "" }, k.id), el("td", {}, k.category || ""),
              el("td", { class: "skill-status" }, `${k.run_status.status} (${k.run_status.runs})`), el("td", {}, ""));
    tr.lastChild.appendChild(run);
    return tr;
  });
  $("#skills tbody").replaceChildren(...rows);
  const labels = $("#teleop-skill");
  if (!labels.options.length) labels.replaceChildren(...answer.skills.map((k) => el("option", { value: k.id }, k.id)));
}

async function refreshMonitors() {
  const answer = await getJson("/api/monitors");
  const rows = Object.entries(answer.monitors).map(([name, m]) => {
    const health = !m.running ? "off" : m.degraded ? "degraded" : m.enabled ? "ok" : "disabled";
    const tr = el("tr", { "data-monitor": name, "data-health": health });
    tr.append(el("td", { title: "plugin " + m.plugin }, name),
              el("td", { class: "health-" + (health === "ok" ? "ok" : health === "degraded" ? "degraded" : "off"), title: m.last_error || "" }, health),
              el("td", {}, m.calls ?? "—"), el("td", {}, m.failures ?? "—"),
              el("td", {}, typeof m.typical_latency_ms === "number" ? fmt(m.typical_latency_ms, 1) + " ms" : "—"), el("td"));
    if (m.running) {
      const toggle = el("button", {}, m.enabled ? "Disable" : "Enable");
      toggle.addEventListener("click", () => act(`/api/monitors/${encodeURIComponent(name)}/${m.enabled ? "disable" : "enable"}`).then(refreshMonitors));
      tr.lastChild.appendChild(toggle);
    }
    return tr;
  });
  $("#monitors tbody").replaceChildren(...rows);
}

// ---- intervention timeline: ground truth against what the robot did ---------------------
async function refreshTimeline() {
  const tl = await getJson("/api/timeline");
  const gt = tl.ground_truth;
  const end = Math.max(tl.duration || 0, gt?.duration || 0, tl.t || 0, ...tl.predicted.map((p) => p.end ?? tl.t), 1);
  const W = Math.max(600, $("#timeline").clientWidth - 10), L = 110, H = 86;
  const x = (t) => L + ((W - L - 10) * t) / end;
  const root = svg("svg", { width: W, height: H });
  root.appendChild(svg("text", { x: 4, y: 24 }, gt ? "ground truth" : "ground truth: none"));
  root.appendChild(svg("text", { x: 4, y: 54 }, "robot"));
  for (const e of gt?.interventions || []) {
    const r = svg("rect", { class: "gt", x: x(e.start), y: 12, width: Math.max(1, x(e.end) - x(e.start)), height: 18 });
    r.appendChild(svg("title", {}, `${e.skill} ${fmt(e.start)}–${fmt(e.end)} s`));
    root.appendChild(r);
  }
  for (const p of tl.predicted) {
    const stop = p.end ?? tl.t;
    const r = svg("rect", { class: "pred" + (p.end === null ? " running" : ""), "data-skill": p.skill, "data-state": p.state,
                            x: x(p.start), y: 42, width: Math.max(1, x(stop) - x(p.start)), height: 18 });
    r.appendChild(svg("title", {}, `${p.skill} ${fmt(p.start)}–${fmt(stop)} s (${p.state})`));
    root.appendChild(r);
  }
  root.appendChild(svg("line", { class: "now", x1: x(tl.t), x2: x(tl.t), y1: 6, y2: 66 }));
  for (let i = 0; i <= 5; i++) root.appendChild(svg("text", { x: x((end * i) / 5) - 8, y: 80 }, fmt((end * i) / 5, 0) + " s"));
  $("#timeline").replaceChildren(root);
  $("#timeline-info").textContent = gt ? `${gt.interventions.length} annotated, ${tl.predicted.length} by the robot`
                                       : `${tl.predicted.length} by the robot (no annotations for this source)`;
}

// ---- the live stream ---------------------------------------------------------------------
const slow = {
  state: throttle(() => refreshState().catch(() => {}), 500),
  skills: throttle(() => refreshSkills().catch(() => {}), 1000),
  monitors: throttle(() => refreshMonitors().catch(() => {}), 1000),
  timeline: throttle(() => refreshTimeline().catch(() => {}), 1000),
  decisions: throttle(() => refreshDecisions().catch(() => {}), 250),
  speech: throttle(() => refreshSpeech().catch(() => {}), 500),
};

function onUpdate(u) {
  $("#cycle").textContent = u.cycle;
  $("#time").textContent = fmt(u.t, 1);
  const run = $("#run-state");
  run.dataset.state = u.running ? "running" : "ended";
  run.textContent = u.running ? "running" : u.complete ? "ended (complete)" : "ended";
  renderRobot(u.robot);
  renderControl(u.robot.report);
  const stepsText = JSON.stringify(u.steps || {});
  if (stepsText !== state.last.steps) {
    state.last.steps = stepsText;
    state.steps = u.steps || {};
    renderDag();
  }
  if (u.decisions_next > state.cursor) slow.decisions();
  if (u.speech !== state.last.speech) { state.last.speech = u.speech; slow.speech(); }
  const monitorsText = JSON.stringify(u.monitors);
  if (monitorsText !== state.last.monitors) { state.last.monitors = monitorsText; slow.monitors(); }
  if (u.runs !== state.last.runs || u.robot.busy !== state.last.busy) {
    state.last.runs = u.runs;
    state.last.busy = u.robot.busy;
    slow.skills();
    slow.timeline();
  }
  slow.state();
  refreshFrame(u.frame);
}

// ---- robot control (External Control API): pose readout, moves, gripper, teach-in ---------
function renderControl(report) {
  const r = report || {};
  const joints = $("#robot-joints");
  if (Array.isArray(r.joints)) {
    joints.dataset.joints = JSON.stringify(r.joints);
    joints.textContent = r.joints.map((q) => fmt(q, 3)).join("  ");
  }
  if (r.tcp && Array.isArray(r.tcp.position)) {
    $("#robot-tcp").dataset.position = JSON.stringify(r.tcp.position);
    $("#robot-tcp").textContent = `xyz ${r.tcp.position.map((v) => fmt(v, 3)).join(" ")} · q ${r.tcp.orientation.map((v) => fmt(v, 3)).join(" ")}`;
  }
  if (typeof r.gripper === "number") {
    const g = $("#robot-gripper");
    g.dataset.gripper = String(r.gripper);
    g.textContent = r.gripper <= 0.01 ? "open" : r.gripper >= 0.99 ? "closed" : fmt(r.gripper, 2);
  }
  const names = Array.isArray(r.positions) ? r.positions : null;
  if (names && JSON.stringify(names) !== state.last.positions) {
    state.last.positions = JSON.stringify(names);
    const select = $("#position-select");
    const chosen = select.value;
    select.replaceChildren(...names.map((n) => el("option", { value: n }, n)));
    if (names.includes(chosen)) select.value = chosen;
  }
}

function initControl() {
  $("#move-position").addEventListener("click", () => {
    const position = $("#position-select").value;
    if (position) act("/api/robot/move", { position, linear: $("#move-linear").checked });
  });
  $("#gripper-open").addEventListener("click", () => act("/api/robot/gripper", { action: "open" }));
  $("#gripper-close").addEventListener("click", () => act("/api/robot/gripper", { action: "close" }));
  $("#teach").addEventListener("click", () => {
    const name = $("#teach-name").value.trim();
    if (!name) return say("teach: type a name for the current pose first", true);
    act("/api/robot/teach", { name, replace: $("#teach-replace").checked });
  });
}

// ---- teleoperation (docs/teleop.md): the controller switch, a held deadman, twists from the
// keyboard or a gamepad streamed to POST /api/teleop/input, and the labels ---------------
const teleop = { active: false, held: false, sent: false, keys: new Set(), timer: null, gripper: null };
const TELEOP_KEYS = { w: [0, 1], s: [0, -1], a: [1, 1], d: [1, -1], r: [2, 1], f: [2, -1] };  // axis, sign

function gamepad() {
  return navigator.getGamepads ? [...navigator.getGamepads()].find((p) => p && p.connected) : null;
}

function teleopTwist() {
  const v = Math.min(Math.max(Number($("#teleop-speed").value) || 0.05, 0.005), 0.25);
  const twist = [0, 0, 0, 0, 0, 0];
  for (const k of teleop.keys) twist[TELEOP_KEYS[k][0]] += TELEOP_KEYS[k][1] * v;
  const pad = gamepad();
  if (pad) {  // left stick: x forward, y left; right stick vertical: z
    const axis = (i) => (Math.abs(pad.axes[i] || 0) < 0.1 ? 0 : pad.axes[i]);
    twist[0] -= axis(1) * v;
    twist[1] -= axis(0) * v;
    twist[2] -= axis(3) * v;
  }
  return twist;
}

function teleopHeld() {
  const pad = gamepad();
  return teleop.held || Boolean(pad && pad.buttons[0] && pad.buttons[0].pressed);
}

function sendTeleop(deadman) {
  const headers = { ...authHeaders(), "Content-Type": "application/json" };
  const input = { twist: deadman ? teleopTwist() : [0, 0, 0, 0, 0, 0], deadman };
  if (deadman && teleop.gripper !== null) {  // G toggled the gripper: sent once, with the deadman held
    input.gripper = teleop.gripper;
    teleop.gripper = null;
  }
  const body = JSON.stringify(input);
  return fetch("/api/teleop/input", { method: "POST", headers, body }).catch(() => {});
}

// Every 50 ms while teleoperated: the twist while the deadman is held, one release after.
function teleopTick() {
  const held = teleop.active && teleopHeld();
  if (held || teleop.sent) sendTeleop(held);
  teleop.sent = held;
  $("#teleop-deadman").dataset.held = String(held);
}

function holdDeadman(on) {
  if (teleop.held === on) return;
  teleop.held = on;
  teleopTick();  // at once, not at the next tick: a release stops the arm now
}

async function refreshTeleop() {
  const t = await getJson("/api/teleop");
  teleop.active = t.active;
  const mode = $("#teleop-mode");
  mode.dataset.mode = t.mode;
  mode.textContent = t.active ? `teleop (run ${t.run})` : t.mode;
  $("#teleop-stop").textContent = t.arm && t.arm.last_stop ? t.arm.last_stop : "—";
  const label = $("#teleop-label");
  label.dataset.skill = t.label ? t.label.skill : "";
  label.textContent = t.label ? `${t.label.skill} since t = ${fmt(t.label.start, 1)} s` : `none open (${t.interventions} labeled)`;
  if (teleop.active && !teleop.timer) teleop.timer = setInterval(teleopTick, 50);
  if (!teleop.active && teleop.timer) {
    clearInterval(teleop.timer);
    teleop.timer = null;
    teleop.sent = false;
  }
}

function initTeleop() {
  $("#teleop-start").addEventListener("click", () =>
    act("/api/teleop/start", { cancel_running: $("#teleop-cancel").checked }).then(refreshTeleop));
  $("#teleop-end").addEventListener("click", () => act("/api/teleop/end", {}).then(refreshTeleop));
  $("#label-start").addEventListener("click", () => act("/api/teleop/label", { skill: $("#teleop-skill").value }));
  $("#label-end").addEventListener("click", () => act("/api/teleop/label", { end: true }));
  const deadman = $("#teleop-deadman");
  deadman.addEventListener("pointerdown", (e) => { deadman.setPointerCapture(e.pointerId); holdDeadman(true); });
  for (const type of ["pointerup", "pointercancel", "lostpointercapture"]) deadman.addEventListener(type, () => holdDeadman(false));
  const typing = (e) => e.target.closest("input, select, textarea");
  document.addEventListener("keydown", (e) => {
    if (typing(e)) return;
    if (e.key === " ") { e.preventDefault(); holdDeadman(true); }
    else if (TELEOP_KEYS[e.key.toLowerCase()]) teleop.keys.add(e.key.toLowerCase());
    else if (e.key.toLowerCase() === "g" && !e.repeat) {
      const closed = Number($("#robot-gripper").dataset.gripper) > 0.5;
      teleop.gripper = closed ? 0 : 1;
    }
  });
  document.addEventListener("keyup", (e) => {
    if (e.key === " ") holdDeadman(false);
    teleop.keys.delete(e.key.toLowerCase());
  });
  // A page that loses the focus lets go of everything.
  window.addEventListener("blur", () => { teleop.keys.clear(); holdDeadman(false); });
  document.addEventListener("visibilitychange", () => { if (document.hidden) { teleop.keys.clear(); holdDeadman(false); } });
  setInterval(() => refreshTeleop().catch(() => {}), 500);
}

function connect() {
  const source = new EventSource("/api/events");
  source.addEventListener("update", (e) => onUpdate(JSON.parse(e.data)));
  source.onerror = () => {
    const run = $("#run-state");
    run.dataset.state = "offline";
    run.textContent = "disconnected";
  };
}

async function start() {
  $("#stop").addEventListener("click", () => act("/api/robot/stop"));
  $("#recover").addEventListener("click", () => act("/api/robot/recover"));
  initControl();
  initTeleop();
  $("#utterance-form").addEventListener("submit", (e) => {
    e.preventDefault();
    const text = $("#utterance").value.trim();
    if (text) act("/api/utterance", { text }).then(() => { $("#utterance").value = ""; });
  });
  if (!(await openSession())) say("unauthorized: paste the token aura-host printed into the token field", true);
  try {
    const health = await getJson("/api/health");
    $("#task-name").textContent = health.task;
    state.dag = await getJson("/api/dag");
    for (const n of state.dag.nodes) state.steps[n.id] = n.status;
    renderDag();
    await Promise.all([refreshSkills(), refreshMonitors(), refreshState(), refreshDecisions(), refreshTimeline()]);
  } catch (e) {
    say("cannot read the API: " + e, true);
  }
  connect();
}

window.addEventListener("resize", () => slow.timeline());
start();

// The site page: polls GET /api/cells every 500 ms and keeps one card per cell (its
// state's colour, stale mark, last decision, decision count, age of its last message and
// a snapshot summary). Text only goes in through textContent: cell data is never markup.
"use strict";

const kPollMs = 500;
const cards = new Map();  // cell name -> its <section>

function age(seconds) {
  if (typeof seconds !== "number") return "";
  if (seconds < 60) return `${seconds.toFixed(1)} s ago`;
  if (seconds < 3600) return `${Math.floor(seconds / 60)} min ago`;
  return `${(seconds / 3600).toFixed(1)} h ago`;
}

function decisionText(d) {
  if (!d) return "none";
  let text = d.decision || "?";
  if (d.action) text += ` ${d.action}`;
  if (typeof d.t === "number") text += ` (t = ${d.t.toFixed(1)} s)`;
  return text;
}

function snapshotText(s) {
  if (!s) return "none";
  const parts = [];
  if (s.robot_status) parts.push(`robot ${s.robot_status}`);
  if (typeof s.steps_total === "number") parts.push(`steps ${s.steps_completed}/${s.steps_total}`);
  if (s.phase) parts.push(`phase ${s.phase}`);
  if (s.error) parts.push(`error ${s.error}`);
  parts.push(age(s.age_s));
  return parts.join(" · ");
}

function runText(status) {
  if (!status) return "";
  const parts = [];
  if (typeof status.t === "number") parts.push(`t = ${status.t.toFixed(1)} s`);
  if (typeof status.frames === "number") parts.push(`${status.frames} frames`);
  if (status.stopped_by) parts.push(`stopped by ${status.stopped_by}`);
  if (status.publish_dropped) parts.push(`${status.publish_dropped} dropped`);
  return parts.join(" · ");
}

function card(name) {
  let section = cards.get(name);
  if (section) return section;
  section = document.getElementById("cell-template").content.firstElementChild.cloneNode(true);
  section.dataset.cell = name;
  section.querySelector(".name").textContent = name;
  cards.set(name, section);
  return section;
}

function render(site) {
  document.getElementById("prefix").textContent = `${site.prefix}/+`;
  const broker = document.getElementById("broker");
  broker.dataset.connected = String(site.broker.connected);
  broker.textContent = site.broker.connected ? `broker ${site.broker.host}:${site.broker.port}`
                                             : `broker away: ${site.broker.last_error || "connecting"}`;
  const main = document.getElementById("cells");
  const seen = new Set();
  for (const cell of site.cells) {
    seen.add(cell.cell);
    const section = card(cell.cell);
    section.dataset.state = cell.state;
    section.dataset.stale = String(cell.stale);
    section.querySelector(".state").textContent = cell.state;
    section.querySelector(".last-decision").textContent = decisionText(cell.last_decision);
    const reported = cell.status && typeof cell.status.decisions === "number" ? ` (cell: ${cell.status.decisions})` : "";
    section.querySelector(".decisions").textContent = `${cell.counts.decisions}${reported}`;
    section.querySelector(".age").textContent = age(cell.age_s);
    section.querySelector(".snapshot").textContent = snapshotText(cell.snapshot);
    section.querySelector(".run").textContent = runText(cell.status);
    main.appendChild(section);  // keeps the cards in the answer's (name) order
  }
  for (const [name, section] of cards) {
    if (!seen.has(name)) {
      section.remove();
      cards.delete(name);
    }
  }
  document.getElementById("no-cells").hidden = site.cells.length > 0;
  const counts = {};
  for (const cell of site.cells) counts[cell.state] = (counts[cell.state] || 0) + 1;
  document.getElementById("summary").textContent =
    `${site.cells.length} cells` + Object.entries(counts).map(([s, n]) => ` · ${n} ${s}`).join("");
}

async function poll() {
  const message = document.getElementById("message");
  try {
    const response = await fetch("/api/cells", { cache: "no-store" });
    if (!response.ok) throw new Error(`GET /api/cells: ${response.status}`);
    render(await response.json());
    message.textContent = "";
    message.className = "";
  } catch (e) {
    message.textContent = `aura-site unreachable: ${e.message}`;
    message.className = "error";
  }
  setTimeout(poll, kPollMs);
}

poll();

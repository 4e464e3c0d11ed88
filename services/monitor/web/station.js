// The web ground station: the monitor's feed (ws /ws, subprotocol coopnav.station.v1, JSON
// messages: hello, snapshot, bias, event, alarm; docs/ground-station.md) drawn as a vehicles
// table, the formation around the chief, the join/leave timeline, the alarms and uPlot time
// plots of the chief's biases with +-3 sigma. window.__station holds what the page received,
// for tests and for reading in the console.
"use strict";

const MG_PER_MPS2 = 1000 / 9.80665;
const DEGH_PER_RADPS = (180 / Math.PI) * 3600;
const MAX_POINTS = 3000;
const AXES = ["x", "y", "z"];

const station = (window.__station = {
  connected: false,
  snapshots: 0,
  vehicles: {},        // id -> the newest snapshot row
  leaves: {},          // id -> Date.now() when the page showed its leave (vehicle or service)
  events: [],
  alarms: {},          // key -> alarm
  biasPoints: 0,       // bias messages received
  plotted: 0,          // points handed to the plots at the last redraw
  chief: null,
  scored: false,
  t_s: null,
});

const $ = (id) => document.getElementById(id);
const fmt = (x, d = 2) => (x === null || x === undefined || !isFinite(x) ? "–" : Number(x).toFixed(d));
const text = (s) => String(s ?? "–").replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);

// ------------------------------------------------------------------ bias plots (uPlot)

const series = { t: [], est: [[], [], [], [], [], []], sig: [[], [], [], [], [], []], err: [[], [], [], [], [], []] };
const plots = { est: [], err: [] };
let dirty = false;

function makePlots() {
  if (typeof uPlot === "undefined") {
    $("noplot").classList.remove("hidden");
    return;
  }
  const names = ["acc x mg", "acc y mg", "acc z mg", "gyro x deg/h", "gyro y deg/h", "gyro z deg/h"];
  const width = Math.max(300, Math.floor((document.body.clientWidth - 60) / 3));
  for (const kind of ["est", "err"]) {
    for (let i = 0; i < 6; ++i) {
      const opts = {
        title: (kind === "est" ? "estimate " : "error ") + names[i],
        width, height: 170,
        scales: { x: { time: false } },
        legend: { show: false },
        series: [
          { label: "t s" },
          { label: kind === "est" ? "estimate" : "error", stroke: kind === "est" ? "#1f5fbf" : "#c03030", width: 1.5 },
          { label: "+3σ", stroke: "#888", dash: [4, 3], width: 1 },
          { label: "-3σ", stroke: "#888", dash: [4, 3], width: 1 },
        ],
        axes: [{ label: "t s" }, { size: 64 }],
      };
      plots[kind].push(new uPlot(opts, [[], [], [], []], $(kind === "est" ? "bias" : "err")));
    }
  }
}

function addBias(m) {
  if (station.chief === null) station.chief = m.vehicle;
  if (m.vehicle !== station.chief) return;
  ++station.biasPoints;
  series.t.push(m.t_s);
  for (let i = 0; i < 3; ++i) {
    const put = (k, j, v, s) => series[k][j].push(v === null || v === undefined ? null : v * s);
    put("est", i, m.acc_b_mps2?.[i], MG_PER_MPS2);
    put("est", i + 3, m.gyro_b_radps?.[i], DEGH_PER_RADPS);
    put("sig", i, m.acc_sigma_b_mps2?.[i], MG_PER_MPS2);
    put("sig", i + 3, m.gyro_sigma_b_radps?.[i], DEGH_PER_RADPS);
    put("err", i, m.acc_err_b_mps2?.[i], MG_PER_MPS2);
    put("err", i + 3, m.gyro_err_b_radps?.[i], DEGH_PER_RADPS);
  }
  if (series.t.length > MAX_POINTS) {
    series.t.shift();
    for (const k of ["est", "sig", "err"]) for (const s of series[k]) s.shift();
  }
  dirty = true;
}

function redrawPlots() {
  if (!dirty || plots.est.length === 0) return;
  dirty = false;
  const scored = series.err.some((s) => s.some((v) => v !== null));
  for (let i = 0; i < 6; ++i) {
    const est = series.est[i], sig = series.sig[i], err = series.err[i];
    const band = (base) => [
      base.map((v, k) => (v === null || sig[k] === null ? null : v + 3 * sig[k])),
      base.map((v, k) => (v === null || sig[k] === null ? null : v - 3 * sig[k])),
    ];
    const [hi, lo] = band(est);
    plots.est[i].setData([series.t.slice(), est.slice(), hi, lo]);
    if (scored) {
      const zero = err.map(() => 0);
      const [ehi, elo] = band(zero);
      plots.err[i].setData([series.t.slice(), err.slice(), ehi, elo]);
    }
  }
  $("err").classList.toggle("hidden", !scored);
  $("err-title").classList.toggle("hidden", !scored);
  $("bias-vehicle").textContent = station.chief ? "(" + station.chief + ")" : "";
  station.plotted = series.t.length;
}

// ------------------------------------------------------------------ vehicles table

function row(v) {
  const services = (v.services || [])
    .map((s) => `<span class="svc ${s.alive ? "up" : "down"}" title="${text(s.state)} ${text(s.phase)} ${text(s.reason)}">${text(s.name)}</span>`)
    .join("");
  const c = v.cdgnss;
  const fixClass = (s) => (s === "fixed" ? "fixed" : s === "float" ? "float" : "");
  const vision = v.role === "deputy" ? String(v.detections ?? 0) : v.vision ? String(v.vision.detections) : "–";
  const f = v.filter;
  const gates = f ? Object.entries(f.gate_by_source || {}).map(([k, n]) => `${k} ${n}`).join(", ") || "0" : "–";
  return `<tr id="v-${text(v.id)}" class="${v.online ? "" : "gone"}" data-online="${v.online}">
    <td>${text(v.id)}</td><td>${text(v.role)}</td><td>${v.online ? "online" : "gone"}</td><td>${services}</td>
    <td class="${fixClass(v.fix)}">${text(v.fix)}</td>
    <td class="${c ? fixClass(c.status) : ""}">${c ? text(c.status) + " (" + text(c.chief) + ")" : "–"}</td>
    <td>${c ? fmt(c.fix_ratio, 2) : "–"}</td><td>${c ? fmt(c.age_s, 2) + " / " + fmt(c.since_s, 1) : "–"}</td>
    <td>${vision}</td><td>${v.vision ? String(v.vision.rejections) : "–"}</td>
    <td>${f ? text(f.phase) + (f.mode ? " / " + text(f.mode) : "") : "–"}</td><td>${gates}</td></tr>`;
}

function renderTable() {
  const rows = Object.values(station.vehicles).sort((a, b) => (a.role === b.role ? (a.id < b.id ? -1 : 1) : a.role === "chief" ? -1 : 1));
  document.querySelector("#vehicles tbody").innerHTML = rows.map(row).join("");
}

// ------------------------------------------------------------------ formation (canvas plan view)

let formations = [];

function renderFormation() {
  const cv = $("formation"), ctx = cv.getContext("2d");
  ctx.clearRect(0, 0, cv.width, cv.height);
  const f = formations.find((x) => x.chief === station.chief) || formations[0];
  const body = document.querySelector("#baselines tbody");
  if (!f) {
    body.innerHTML = "";
    return;
  }
  let extent = 10;
  for (const d of f.deputies)
    if (d.r_sd_ned_m) extent = Math.max(extent, Math.abs(d.r_sd_ned_m[0] ?? 0), Math.abs(d.r_sd_ned_m[1] ?? 0));
  extent *= 1.25;
  const cx = cv.width / 2, cy = cv.height / 2, scale = (Math.min(cv.width, cv.height) / 2 - 20) / extent;
  ctx.strokeStyle = "#ddd";
  ctx.fillStyle = "#666";
  ctx.font = "11px sans-serif";
  ctx.beginPath();
  ctx.moveTo(cx, 10); ctx.lineTo(cx, cv.height - 10); ctx.moveTo(10, cy); ctx.lineTo(cv.width - 10, cy);
  ctx.stroke();
  ctx.fillText("N", cx + 4, 18);
  ctx.fillText("E", cv.width - 18, cy - 4);
  const tick = Math.pow(10, Math.floor(Math.log10(extent)));
  ctx.fillText(`grid ${tick} m`, 10, cv.height - 8);
  ctx.strokeStyle = "#eee";
  for (let r = tick; r <= extent; r += tick) {
    ctx.beginPath(); ctx.arc(cx, cy, r * scale, 0, 2 * Math.PI); ctx.stroke();
  }
  ctx.fillStyle = "#222";
  ctx.beginPath(); ctx.arc(cx, cy, 6, 0, 2 * Math.PI); ctx.fill();
  ctx.fillText(f.chief, cx + 8, cy + 14);
  for (const d of f.deputies) {
    const r = d.r_sd_ned_m, s = d.sigma_ned_m;
    if (!r || r[0] === null || r[1] === null) continue;
    const x = cx + r[1] * scale, y = cy - r[0] * scale;
    const stale = d.since_s > 5;
    ctx.strokeStyle = stale ? "#bbb" : d.status === "fixed" ? "#2a8a3a" : "#c07000";
    ctx.fillStyle = ctx.strokeStyle;
    ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(x, y); ctx.stroke();
    ctx.beginPath(); ctx.arc(x, y, 4, 0, 2 * Math.PI); ctx.fill();
    if (s && s[0] !== null && s[1] !== null) {
      ctx.beginPath();
      ctx.ellipse(x, y, Math.max(1, 3 * s[1] * scale), Math.max(1, 3 * s[0] * scale), 0, 0, 2 * Math.PI);
      ctx.stroke();
    }
    const label = `${d.id} (D ${fmt(r[2], 1)} m)`;
    const w = ctx.measureText(label).width;  // kept inside the canvas
    ctx.fillText(label, x + 8 + w > cv.width - 4 ? x - 8 - w : x + 8, y - 6);
  }
  body.innerHTML = f.deputies
    .map((d) => {
      const r = d.r_sd_ned_m || [], s = d.sigma_ned_m || [];
      return `<tr><td>${text(d.id)}</td><td>${fmt(r[0])}</td><td>${fmt(r[1])}</td><td>${fmt(r[2])}</td>
        <td>${fmt(3 * s[0], 3)} / ${fmt(3 * s[1], 3)} / ${fmt(3 * s[2], 3)}</td><td>${text(d.status)}</td></tr>`;
    })
    .join("");
}

// ------------------------------------------------------------------ timeline and alarms

function renderTimeline() {
  const cv = $("timeline"), ctx = cv.getContext("2d");
  ctx.clearRect(0, 0, cv.width, cv.height);
  const now = station.t_s ?? 0;
  // One lane per vehicle/service, alive from its join to its leave (from the start when the
  // first event heard of it is a leave, or none was heard while it is alive).
  const lanes = new Map();
  for (const v of Object.values(station.vehicles))
    for (const s of v.services || []) lanes.set(v.id + "/" + s.name, []);
  for (const e of station.events) {
    if ((e.kind !== "join" && e.kind !== "leave") || !e.service) continue;  // service lanes only
    const key = e.vehicle + "/" + e.service;
    if (!lanes.has(key)) lanes.set(key, []);
    lanes.get(key).push(e);
  }
  const keys = [...lanes.keys()].sort();
  const t0 = Math.min(0, ...station.events.map((e) => e.t_s ?? 0));
  const span = Math.max(1, now - t0);
  const left = 130, right = cv.width - 10, h = Math.min(18, (cv.height - 30) / Math.max(1, keys.length));
  const X = (t) => left + ((t - t0) / span) * (right - left);
  ctx.font = "11px sans-serif";
  keys.forEach((key, i) => {
    const y = 10 + i * h;
    ctx.fillStyle = "#222";
    ctx.fillText(key, 4, y + h * 0.7);
    const evs = lanes.get(key);
    let since = evs.length === 0 || evs[0].kind === "leave" ? t0 : null;
    if (evs.length === 0) {
      const [vid, sname] = key.split("/");
      const svc = (station.vehicles[vid]?.services || []).find((x) => x.name === sname);
      if (!svc || !svc.alive) since = null;
    }
    for (const e of evs) {
      if (e.kind === "join") since = e.t_s;
      else {
        if (since !== null) { ctx.fillStyle = "#7cc58a"; ctx.fillRect(X(since), y + 2, X(e.t_s) - X(since), h - 4); }
        ctx.fillStyle = "#b03030"; ctx.fillRect(X(e.t_s) - 1, y, 3, h);
        since = null;
      }
    }
    if (since !== null) { ctx.fillStyle = "#7cc58a"; ctx.fillRect(X(since), y + 2, X(now) - X(since), h - 4); }
  });
  ctx.fillStyle = "#666";
  ctx.fillText(`${fmt(t0, 0)} s`, left, cv.height - 6);
  ctx.fillText(`${fmt(now, 0)} s`, right - 40, cv.height - 6);
}

function logEvent(e) {
  const li = document.createElement("li");
  li.className = e.kind;
  const what = e.kind === "phase" ? `${e.service} phase ${e.phase}` : `${e.service ? "service " + e.service : e.topic} ${e.kind}${e.reason ? " (" + e.reason + ")" : ""}`;
  li.textContent = `${fmt(e.t_s, 1)} s  ${e.vehicle}  ${what}`;
  const ul = $("events");
  ul.insertBefore(li, ul.firstChild);
  while (ul.children.length > 200) ul.removeChild(ul.lastChild);
}

function renderAlarms() {
  const list = Object.values(station.alarms);
  $("alarms").innerHTML = list.length
    ? list.map((a) => `<li data-kind="${text(a.kind)}">${fmt(a.since_s, 1)} s  ${text(a.kind)}  ${text(a.vehicle)}${a.subject ? "/" + text(a.subject) : ""}: ${text(a.text)}</li>`).join("")
    : '<li class="none">none</li>';
  $("summary").textContent = `${Object.keys(station.vehicles).length} vehicles, ${list.length} alarms`;
}

// ------------------------------------------------------------------ the feed

function onSnapshot(s) {
  if (!s) return;
  ++station.snapshots;
  station.t_s = s.t_s;
  station.scored = s.scored;
  station.vehicles = {};
  for (const v of s.vehicles) station.vehicles[v.id] = v;
  if (station.chief === null) {
    const c = s.vehicles.find((v) => v.role === "chief");
    if (c) station.chief = c.id;
  }
  formations = s.formations;
  station.alarms = {};
  for (const a of s.alarms) station.alarms[a.kind + "|" + a.vehicle + "|" + a.subject] = a;
  $("clock").textContent = `t = ${fmt(s.t_s, 1)} s`;
  renderTable();
  renderFormation();
  renderAlarms();
  renderTimeline();
}

function onEvent(e, live) {
  station.events.push(e);
  if (station.events.length > 2000) station.events.shift();
  if (live) logEvent(e);
  if (e.kind === "leave") {
    station.leaves[e.vehicle] = Date.now();
    // Shown at once, before the next snapshot.
    const v = station.vehicles[e.vehicle];
    if (v) {
      if (!e.service) v.online = false;
      for (const s of v.services || []) if (s.name === e.service) { s.alive = false; s.reason = e.reason; }
      renderTable();
    }
  }
}

function onAlarm(a) {
  const key = a.kind + "|" + a.vehicle + "|" + a.subject;
  if (a.active) station.alarms[key] = a;
  else delete station.alarms[key];
  renderAlarms();
}

function onMessage(m) {
  switch (m.type) {
    case "hello":
      for (const b of m.bias || []) addBias(b);
      for (const e of m.events || []) (e.type === "alarm" ? null : onEvent(e, true));
      onSnapshot(m.snapshot);
      break;
    case "snapshot": onSnapshot(m); break;
    case "bias": addBias(m); break;
    case "event": onEvent(m, true); renderTimeline(); break;
    case "alarm": onAlarm(m); break;
  }
}

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`, "coopnav.station.v1");
  ws.onopen = () => {
    station.connected = true;
    $("conn").textContent = "live";
    $("conn").className = "conn on";
  };
  ws.onmessage = (ev) => onMessage(JSON.parse(ev.data));
  ws.onclose = () => {
    station.connected = false;
    $("conn").textContent = "disconnected, retrying";
    $("conn").className = "conn off";
    setTimeout(connect, 1000);
  };
}

makePlots();
setInterval(redrawPlots, 250);
connect();

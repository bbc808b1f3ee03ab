// visual_servoing_tesse dashboard: state over a websocket, commands as small JSON POSTs.
"use strict";

const $ = (id) => document.getElementById(id);
const COLORS = ["#1f5fbf", "#d9480f", "#2f9e44", "#9c36b5", "#e8590c", "#0c8599", "#c2255c",
                "#5c940d", "#364fc7", "#a61e4d", "#495057", "#f08c00"];
const MAX_POINTS = 6000;

const plot = { keys: [], data: {}, chart: null, paused: false, points: 0, t0: null, dirty: true };
let laneGt = null;
let car = { front: 2.25, rear: 2.25, half_width: 0.95 };   // until the server sends the robot's
let last = null;

async function post(path, body) {
  const r = await fetch(path, { method: "POST", headers: { "Content-Type": "application/json" },
                                body: JSON.stringify(body) });
  let data = {};
  try { data = await r.json(); } catch (e) { /* empty body */ }
  if (!r.ok) throw new Error(data.error || `HTTP ${r.status}`);
  return data;
}

// ------------------------------------------------------------------ websocket state
function connect() {
  const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
  ws.onopen = () => { $("link").textContent = "live"; $("link").className = "good"; };
  ws.onclose = () => {
    $("link").textContent = "lost, retrying"; $("link").className = "bad";
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => onState(JSON.parse(ev.data));
}

function fmt(v, d = 2) { return v === null || v === undefined ? "-" : Number(v).toFixed(d); }
function deg(r) { return r === null || r === undefined ? "-" : (r * 180 / Math.PI).toFixed(1); }

// Text and classes are written only when they change: each write of the DOM costs the
// browser a style, layout and paint pass, several a second for a page left open.
function setText(id, text, cls) {
  const el = $(id);
  if (el.textContent !== text) el.textContent = text;
  if (cls !== undefined && el.className !== cls) el.className = cls;
}
function setDisabled(id, v) { if ($(id).disabled !== v) $(id).disabled = v; }

function onState(s) {
  last = s;
  const c = s.controller;
  setText("ctl-state", c.running ? `running (${c.mode})` : (c.paused ? "paused" : "stopped"),
          c.running ? "good" : "");
  setDisabled("ctl-start", c.running);
  setDisabled("ctl-stop", !c.running && !c.started_here);
  setText("phase", c.running ? (s.phase || "-") : (s.phase ? `- (last: ${s.phase})` : "-"));
  setText("drive", s.drive
    ? `${fmt(s.drive.speed)} m/s, ${deg(s.drive.steer)}\u00b0 from ${s.drive.from}` : "-");
  setText("rtf", s.rtf === null ? "-" : `x${fmt(s.rtf)} real time`);
  setText("fps", `${fmt(s.camera_fps, 0)} fps`);
  const t = s.teleop;
  setText("teleop-state", t.paused_by ? `paused: ${t.paused_by} drives`
    : t.active ? `teleop: ${fmt(t.speed)} m/s, ${deg(t.steer)}\u00b0` : "teleop idle (press a key)");
  if (s.lane_gt) laneGt = s.lane_gt;
  if (s.car) car = s.car;
  if (s.default_series && !defaultSeries.length) {   // the plots a page starts with
    defaultSeries = s.default_series;
    defaultSeries.forEach(ensureSeries);
    if (!topicChosen) loadTopics();
  }
  if (c.params && !paramsShown) loadParams();
  if (!c.params && paramsShown) { paramsShown = false; $("params").innerHTML = '<p class="msg">the controller is not running</p>'; }
  addSamples(s.samples || {});
  if (!document.hidden) drawTop(s);
}

// ------------------------------------------------------------------ plots
function ensureSeries(key) {
  if (plot.keys.includes(key)) return;
  plot.keys.push(key);
  plot.data[key] = { t: [], v: [] };
  buildChart();
}

function addSamples(samples) {
  for (const [key, rows] of Object.entries(samples)) {
    ensureSeries(key);
    const d = plot.data[key];
    for (const [t, v] of rows) {
      if (plot.t0 === null) plot.t0 = t;
      if (d.t.length && t < d.t[d.t.length - 1]) continue;   // sim time went back: skip
      d.t.push(t); d.v.push(v); plot.points++; plot.dirty = true;
    }
    if (d.t.length > MAX_POINTS) { d.t.splice(0, d.t.length - MAX_POINTS); d.v.splice(0, d.v.length - MAX_POINTS); }
  }
  $("plot").dataset.points = plot.points;
}

function plotSize() {
  const w = $("plot").clientWidth || 800;
  return { width: w, height: 260 };
}

function buildChart() {
  if (plot.chart) { plot.chart.destroy(); plot.chart = null; }
  const series = [{ label: "t [s]" }].concat(plot.keys.map((k, i) => ({
    label: k, stroke: COLORS[i % COLORS.length], width: 1.5, spanGaps: true,
    points: { show: false } })));
  const opts = { ...plotSize(), series, legend: { live: true },
                 scales: { x: { time: false } },
                 axes: [{ label: "ROS time [s]" }, { label: "value (errors in m)" }],
                 cursor: { drag: { x: true, y: false } } };
  plot.chart = new uPlot(opts, joined(), $("plot"));
}

function joined() {
  const win = Number($("window").value);
  let tmax = -Infinity;
  for (const k of plot.keys) { const t = plot.data[k].t; if (t.length) tmax = Math.max(tmax, t[t.length - 1]); }
  const tables = plot.keys.map((k) => {
    const d = plot.data[k];
    let i = 0;
    while (i < d.t.length && d.t[i] < tmax - win) i++;
    return [d.t.slice(i), d.v.slice(i)];
  });
  if (!tables.length) return [[]];
  return uPlot.join(tables);
}

function redraw(force) {
  if (!plot.chart || plot.paused || document.hidden) return;
  if (!plot.dirty && force !== true) return;     // nothing new: the plot stays as drawn
  plot.dirty = false;
  const data = joined();
  plot.chart.setData(data);
  if (plot.chart.cursor.left < 0 && data[0].length) plot.chart.setLegend({ idx: data[0].length - 1 });
}

function clearPlot() {
  for (const k of plot.keys) plot.data[k] = { t: [], v: [] };
  plot.points = 0; $("plot").dataset.points = 0;
  redraw(true);
}

function exportCsv() {
  const rows = ["topic_field,time_s,value"];
  for (const k of plot.keys) {
    const d = plot.data[k];
    for (let i = 0; i < d.t.length; i++) rows.push(`${k},${d.t[i]},${d.v[i]}`);
  }
  download(new Blob([rows.join("\n") + "\n"], { type: "text/csv" }), "dashboard_plot.csv");
}

function exportPng() {
  if (!plot.chart) return;
  plot.chart.ctx.canvas.toBlob((b) => download(b, "dashboard_plot.png"));
}

function download(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

let topics = [];
let defaultSeries = [];   // "topic/field" keys, sent with the first state
let topicChosen = false;  // the user picked a topic (else the first default one is shown)
const seriesTopic = (key) => key.slice(0, key.lastIndexOf("/"));
async function loadTopics() {
  try {
    topics = (await (await fetch("/api/topics")).json()).topics || [];
  } catch (e) { return; }
  const sel = $("topic-select");
  // the user's pick stays; so does a default topic once shown (another may appear later)
  const keep = topicChosen || defaultSeries.map(seriesTopic).includes(sel.value) ? sel.value : "";
  sel.innerHTML = "";
  for (const t of topics) sel.add(new Option(`${t.topic} (${t.type})`, t.topic));
  if (keep) sel.value = keep;
  else {
    const first = defaultSeries.map(seriesTopic).find((x) => topics.some((t) => t.topic === x));
    if (first) sel.value = first;
  }
  fillFields();
}

function fillFields() {
  const t = topics.find((x) => x.topic === $("topic-select").value);
  const sel = $("field-select");
  sel.innerHTML = "";
  for (const f of (t ? t.fields : [])) sel.add(new Option(f, f));
}

async function addSeries() {
  $("plot-msg").textContent = "";
  try {
    const r = await post("/api/series", { topic: $("topic-select").value, field: $("field-select").value });
    ensureSeries(r.series);
  } catch (e) { $("plot-msg").textContent = e.message; }
}

// ------------------------------------------------------------------ top-down view
function drawTop(s) {
  const cv = $("topdown"), g = cv.getContext("2d");
  const W = cv.width, H = cv.height;
  g.clearRect(0, 0, W, H);
  if (!s.pose) { g.fillStyle = "#667085"; g.fillText("no odometry yet", 20, 24); return; }
  const [cx, cy, yaw] = s.pose;
  const pts = [[cx, cy]];
  for (const p of [s.cone_est, s.cone_gt]) if (p && p[0] !== null) pts.push(p);
  let minx = Math.min(...pts.map((p) => p[0])), maxx = Math.max(...pts.map((p) => p[0]));
  let miny = Math.min(...pts.map((p) => p[1])), maxy = Math.max(...pts.map((p) => p[1]));
  const span = Math.max(24, (maxx - minx) * 1.4, (maxy - miny) * 1.4 * W / H);
  const scale = W / span;                           // px per m
  const mx = (minx + maxx) / 2, my = (miny + maxy) / 2;
  const P = (x, y) => [W / 2 + (x - mx) * scale, H / 2 - (y - my) * scale];
  // grid, 5 m
  g.strokeStyle = "#eceef2"; g.lineWidth = 1;
  const step = 5, x0 = Math.floor((mx - span / 2) / step) * step, y0 = Math.floor((my - span) / step) * step;
  for (let x = x0; x < mx + span / 2 + step; x += step) { const [a] = P(x, 0); g.beginPath(); g.moveTo(a, 0); g.lineTo(a, H); g.stroke(); }
  for (let y = y0; y < my + span + step; y += step) { const [, b] = P(0, y); g.beginPath(); g.moveTo(0, b); g.lineTo(W, b); g.stroke(); }
  const line = (ptsl, color, width, dash = []) => {
    if (!ptsl || ptsl.length < 2) return;
    g.strokeStyle = color; g.lineWidth = width; g.setLineDash(dash); g.beginPath();
    ptsl.forEach((p, i) => { const [a, b] = P(p[0], p[1]); if (i) g.lineTo(a, b); else g.moveTo(a, b); });
    g.stroke(); g.setLineDash([]);
  };
  line(laneGt, "#2f9e44", 2, [8, 6]);
  line(s.trail, "#98a2b3", 1.5);
  if (s.lane_est && s.lane_est[0][0] !== null) line(s.lane_est, "#d9480f", 3);
  const dot = (p, color, r, label, dy) => {
    if (!p || p[0] === null) return;
    const [a, b] = P(p[0], p[1]);
    g.fillStyle = color; g.globalAlpha = 0.8; g.beginPath(); g.arc(a, b, r, 0, 2 * Math.PI); g.fill();
    g.globalAlpha = 1; g.font = "12px system-ui"; g.fillText(label, a + 10, b + dy);
  };
  dot(s.cone_gt, "#2f9e44", 7, "cone (truth)", 16);
  dot(s.cone_est, "#d9480f", 5, "cone (estimate)", -4);
  // car: the robot's footprint (robot.yaml's bumper offset and half width, from the
  // server), base_link_gt at (cx, cy), a white heading arrow whose tip is inside the nose
  const [ca, cb] = P(cx, cy);
  const front = car.front * scale, rear = car.rear * scale, hw = car.half_width * scale;
  g.save(); g.translate(ca, cb); g.rotate(-yaw);
  g.fillStyle = "rgba(31,95,191,0.85)"; g.fillRect(-rear, -hw, front + rear, 2 * hw);
  g.fillStyle = "#fff"; g.beginPath(); g.moveTo(0.97 * front, 0); g.lineTo(0.5 * front, -0.6 * hw);
  g.lineTo(0.5 * front, 0.6 * hw); g.closePath(); g.fill();
  g.restore();
  g.fillStyle = "#1d2330"; g.font = "12px system-ui";
  g.fillText(`car (${fmt(cx, 1)}, ${fmt(cy, 1)}) m, ${deg(yaw)}\u00b0   grid 5 m`, 10, H - 10);
}

// ------------------------------------------------------------------ teleop
const KEYMAP = { ArrowUp: "up", ArrowDown: "down", ArrowLeft: "left", ArrowRight: "right",
                 w: "up", s: "down", a: "left", d: "right", " ": "space", c: "c", q: "q" };
async function key(k) {
  $("teleop-msg").textContent = "";
  try { await post("/api/teleop", { key: k }); } catch (e) { $("teleop-msg").textContent = e.message; }
}
document.addEventListener("keydown", (ev) => {
  if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT" || ev.ctrlKey || ev.metaKey || ev.altKey) return;
  const k = KEYMAP[ev.key] || KEYMAP[ev.key.toLowerCase()];
  if (!k) return;
  ev.preventDefault();
  key(k);
});
for (const b of document.querySelectorAll(".pad button")) b.addEventListener("click", () => key(b.dataset.key));

// ------------------------------------------------------------------ controller + params
let paramsShown = false;
async function loadParams() {
  paramsShown = true;
  let r;
  try { r = await (await fetch("/api/params")).json(); } catch (e) { paramsShown = false; return; }
  if (!r.available) { paramsShown = false; return; }
  const box = $("params");
  box.innerHTML = "";
  let group = null;
  for (const p of r.params) {
    if (p.group !== group) {
      group = p.group;
      const h = document.createElement("div"); h.className = "group"; h.textContent = group || "params"; box.appendChild(h);
    }
    const row = document.createElement("div"); row.className = "param"; row.dataset.name = p.name;
    const lab = document.createElement("label"); lab.textContent = p.name; lab.title = `${p.doc} [${p.min}, ${p.max}]`;
    const out = document.createElement("output"); out.textContent = fmtParam(p, p.value);
    const inp = document.createElement("input"); inp.type = "range"; inp.min = p.min; inp.max = p.max;
    inp.step = p.type === "int" ? 1 : (p.max - p.min) / 1000; inp.value = p.value;
    inp.dataset.param = p.name; inp.title = lab.title;
    inp.addEventListener("input", () => { out.textContent = fmtParam(p, Number(inp.value)); });
    inp.addEventListener("change", async () => {
      row.classList.remove("err");
      try {
        const v = p.type === "int" ? Math.round(Number(inp.value)) : Number(inp.value);
        const res = await post("/api/param", { name: p.name, value: v });
        out.textContent = fmtParam(p, res.value); inp.value = res.value;
      } catch (e) { row.classList.add("err"); out.textContent = "rejected"; out.title = e.message; }
    });
    row.append(lab, out, inp); box.appendChild(row);
  }
  filterParams();
}
function fmtParam(p, v) { return v === null || v === undefined ? "-" : p.type === "int" ? String(v) : Number(v).toPrecision(3); }
function filterParams() {
  const f = $("param-filter").value.toLowerCase();
  for (const row of document.querySelectorAll(".param")) row.style.display = row.dataset.name.includes(f) ? "" : "none";
}

async function controller(action) {
  try { await post("/api/controller", { action }); } catch (e) { alert(e.message); }
}

// ------------------------------------------------------------------ start
$("ctl-start").addEventListener("click", () => controller("start"));
$("ctl-stop").addEventListener("click", () => controller("stop"));
$("topic-select").addEventListener("change", () => { topicChosen = true; fillFields(); });
$("topic-select").addEventListener("focus", loadTopics);
$("add-series").addEventListener("click", addSeries);
$("pause").addEventListener("click", () => { plot.paused = !plot.paused; $("pause").textContent = plot.paused ? "Resume" : "Pause"; });
$("export-csv").addEventListener("click", exportCsv);
$("clear").addEventListener("click", clearPlot);
$("export-png").addEventListener("click", exportPng);
$("window").addEventListener("change", () => redraw(true));
$("param-filter").addEventListener("input", filterParams);
window.addEventListener("resize", () => { if (plot.chart) plot.chart.setSize(plotSize()); });
connect();
loadTopics();
// The camera stream starts after the page has loaded: an endless MJPEG response would
// otherwise keep the page "loading" while no image has arrived yet.
window.addEventListener("load", () => { $("camera").src = "/camera.mjpg"; });
// A hidden tab streams nothing (the dashboard then unsubscribes the camera).
document.addEventListener("visibilitychange", () => {
  $("camera").src = document.hidden ? "data:," : "/camera.mjpg";
});
$("camera").addEventListener("load", () => { $("camera-wait").style.display = "none"; });
setInterval(redraw, 250);
setInterval(loadTopics, 10000);
window.dashboard = { plot, state: () => last };

// The missionctl operator console: draws /api/mission once, then follows /api/stream.
// Plain JavaScript and SVG, no library, nothing fetched but this server's own URLs.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22"];
const WINDOW = 300;        // s of mission time the time series shows
const TRAIL_STEP = 0.05;   // m between trail points
const LOG_LINES = 400;

const token = new URLSearchParams(location.search).get("token");
const auth = token ? {"Authorization": "Bearer " + token} : {};
const $ = (id) => document.getElementById(id);
const byTest = (id) => document.querySelector(`[data-testid="${id}"]`);

let mission = null;
const run = {
  t: 0, state: null, outcome: null, running: true, pose: null, belief: null, motivations: {},
  plan: null, people: [], sounds: [], trail: [], beliefTrail: [], samples: [], lastTransition: null, liveT: -1,
};
let source = null;
let drawing = false;

function el(tag, attrs = {}, parent = null, text = null) {
  const node = document.createElementNS(tag.startsWith("html:") ? "http://www.w3.org/1999/xhtml" : SVG,
                                        tag.replace("html:", ""));
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== null) node.textContent = text;
  if (parent) parent.appendChild(node);
  return node;
}
function html(tag, attrs = {}, parent = null, text = null) { return el("html:" + tag, attrs, parent, text); }
const fmt = (v) => String(+(+v).toFixed(4));
const pt = (p) => `${p[0]},${-p[1]}`;

// ------------------------------------------------------------------ talking to the server
async function post(path, body) {
  const r = await fetch(path, {method: "POST", headers: {...auth, "Content-Type": "application/json"},
                               body: JSON.stringify(body)});
  const data = await r.json().catch(() => ({}));
  const fb = $("feedback");
  fb.textContent = r.ok ? (data.accepted ? "sent: " + describe(data.accepted) : "ok") : data.error || r.statusText;
  fb.classList.toggle("error", !r.ok);
  return r.ok ? data : null;
}
function describe(e) {
  if (e.kind === "request") return `request ${e.name}` + (e.place ? ` from (${e.place.join(", ")})` : "");
  if (e.kind === "button") return `press ${e.name}`;
  if (e.kind === "set") return `set ${e.name} = ${e.value}`;
  if (e.kind === "sound") return `a sound of level ${e.value} at (${e.place.join(", ")})`;
  return JSON.stringify(e);
}
async function clock(body) {
  const c = await post("api/clock", body);
  if (c) showClock(c);
}
function showClock(c) {
  if (!c) return;
  const said = c.paused ? "paused" : `running at ${c.speed}x`;
  byTest("clock-state").textContent = said;
  $("feedback").textContent = "clock: " + said;
  const speed = byTest("speed");
  if (![...speed.options].some((o) => +o.value === c.speed)) {
    html("option", {value: String(c.speed)}, speed, `${c.speed}x`);
  }
  speed.value = [...speed.options].find((o) => +o.value === c.speed).value;
}

// ------------------------------------------------------------------ the parts drawn once
function drawMap() {
  const svg = $("map"), m = mission.map, [x0, y0, x1, y1] = m.bounds, pad = 0.6;
  svg.setAttribute("viewBox", `${x0 - pad} ${-y1 - pad} ${x1 - x0 + 2 * pad} ${y1 - y0 + 2 * pad}`);
  const base = el("g", {class: "base"}, svg);
  for (const r of m.rooms) {
    el("polygon", {points: r.polygon.map(pt).join(" "), class: "room"}, base);
  }
  const shape = (rings) => rings.map((r) => "M" + r.map(pt).join(" L") + " Z").join(" ");
  for (const w of m.walls) el("path", {d: shape(w), class: "wall", "fill-rule": "evenodd"}, base);
  for (const o of m.obstacles) el("path", {d: shape(o), class: "obstacle", "fill-rule": "evenodd"}, base);
  const placed = new Set(m.places.map((p) => p.name));
  for (const r of m.rooms.filter((r) => !placed.has(r.name))) {  // a place of the room's name labels it already
    const xs = r.polygon.map((p) => p[0]), ys = r.polygon.map((p) => p[1]);
    el("text", {x: (Math.min(...xs) + Math.max(...xs)) / 2, y: -Math.max(...ys) + 0.45, class: "room-name"},
       base, r.name);
  }
  for (const p of m.places) {
    const g = el("g", {class: "place", "data-place": p.name}, base);
    el("circle", {cx: p.at[0], cy: -p.at[1], r: 0.09}, g);
    el("text", {x: p.at[0] + 0.15, y: -p.at[1] - 0.12}, g, p.name);
  }
  el("g", {id: "dynamic"}, svg);
  svg.addEventListener("click", clickMap);
}

function drawFsa() {
  const svg = $("fsa"), f = mission.fsa;
  svg.setAttribute("viewBox", `0 0 ${f.width} ${f.height}`);
  svg.setAttribute("width", f.width);
  svg.setAttribute("height", f.height);
  const defs = el("defs", {}, svg);
  for (const [id, cls] of [["arrow", "arrowhead"], ["arrow-x", "arrowhead exception"]]) {
    const mk = el("marker", {id, viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 7, markerHeight: 7,
                             orient: "auto-start-reverse"}, defs);
    el("path", {d: "M0,0 L10,5 L0,10 z", class: cls}, mk);
  }
  const edges = el("g", {class: "edges"}, svg);
  for (const e of f.edges) {
    const g = el("g", {class: `edge ${e.kind}`, "data-from": e.from, "data-to": e.to}, edges);
    el("title", {}, g, `${e.from} -> ${e.to}: ${e.label}`);
    el("path", {d: e.path, "marker-end": e.kind === "exception" ? "url(#arrow-x)" : "url(#arrow)"}, g);
    const label = e.label.length > 26 ? e.label.slice(0, 25) + "…" : e.label;
    el("text", {x: e.label_at[0], y: e.label_at[1], class: "edge-label"}, g, label);
  }
  if (f.start) {
    const s = f.nodes.find((n) => n.name === f.start);
    el("circle", {cx: s.x - 12, cy: s.y + s.h / 2, r: 5, class: "initial"}, svg);
  }
  for (const n of f.nodes) {
    const g = el("g", {class: "node" + (n.terminal ? " terminal" : "") + (n.history ? " history" : ""),
                       "data-state": n.name}, svg);
    if (n.history) {
      el("circle", {cx: n.x + n.w / 2, cy: n.y + n.h / 2, r: n.h / 2}, g);
      el("text", {x: n.x + n.w / 2, y: n.y + n.h / 2 + 4, class: "name"}, g, "H");
      el("title", {}, g, "previous: back to the state before, at the leg it was on");
      continue;
    }
    el("rect", {x: n.x, y: n.y, width: n.w, height: n.h, rx: 6}, g);
    if (n.terminal) el("rect", {x: n.x + 3, y: n.y + 3, width: n.w - 6, height: n.h - 6, rx: 4, class: "inner"}, g);
    el("text", {x: n.x + n.w / 2, y: n.y + 15, class: "name"}, g, n.name);
    el("text", {x: n.x + n.w / 2, y: n.y + 28, class: "label"}, g, n.label);
    if (n.notes.length) {
      el("text", {x: n.x + n.w - 4, y: n.y + 10, class: "note"}, g, "!");
      el("title", {}, g, n.notes.join("\n"));
    }
  }
}

function drawMotivations() {
  const bars = $("bars"), sliders = $("sliders");
  mission.motivations.forEach((m, i) => {
    const row = html("div", {class: "bar-row"}, bars);
    const name = html("span", {class: "bar-name"}, row, m.name);
    name.style.color = COLORS[i % COLORS.length];
    const track = html("div", {class: "track", title: `${m.name}: thresholds ${m.thresholds.join(", ")}`}, row);
    const fill = html("div", {class: "fill", id: `fill-${m.name}`}, track);
    fill.style.background = COLORS[i % COLORS.length];
    for (const th of m.thresholds) {
      const mark = html("div", {class: "threshold", title: `${th}`}, track);
      mark.style.left = `${100 * (th - m.range[0]) / (m.range[1] - m.range[0])}%`;
    }
    html("span", {class: "value", "data-testid": `motivation-${m.name}`}, row, fmt(m.initial));
    const label = html("label", {class: "slider"}, sliders, m.name + " ");
    const input = html("input", {type: "range", min: m.range[0], max: m.range[1], step: 0.01, value: m.initial,
                                 "data-testid": `set-${m.name}`}, label);
    input.addEventListener("change", () => post("api/event", {kind: "set", name: m.name, value: +input.value}));
  });
}

function drawControls() {
  const c = mission.controls;
  const place = $("request-place");
  html("option", {value: ""}, place, "(nowhere)");
  for (const p of mission.map.places) html("option", {value: p.name}, place, p.name);
  if (mission.map.places.some((p) => p.name === "home")) place.value = "home";
  for (const name of c.requests) {
    const b = html("button", {type: "button", "data-testid": `request-${name}`, class: "request"},
                   $("request-buttons"), `request ${name}`);
    b.addEventListener("click", () => {
      const v = place.value, at = v.includes(",") ? v.split(",").map(Number) : v || null;
      post("api/event", at === null ? {kind: "request", name} : {kind: "request", name, place: at});
    });
  }
  if (!c.requests.length) $("requests").hidden = true;
  for (const name of c.buttons) {
    const b = html("button", {type: "button", "data-testid": `press-${name}`, class: "press"},
                   $("press-buttons"), name);
    b.addEventListener("click", () => post("api/event", {kind: "press", name}));
  }
  $("sound").hidden = !c.kinds.includes("sound");
  if (mission.simulated) {
    $("clock").hidden = false;
    for (const k of [0.5, 1, 2, 5, 10, 20, 50, 100]) html("option", {value: String(k)}, byTest("speed"), `${k}x`);
    byTest("pause").addEventListener("click", () => clock({action: "pause"}));
    byTest("resume").addEventListener("click", () => clock({action: "resume"}));
    byTest("step").addEventListener("click", () => clock({action: "step", seconds: 0.1}));
    byTest("speed").addEventListener("change", (e) => clock({action: "speed", speed: +e.target.value}));
  }
}

function clickMap(ev) {
  const svg = $("map"), p = svg.createSVGPoint();
  p.x = ev.clientX; p.y = ev.clientY;
  const q = p.matrixTransform(svg.getScreenCTM().inverse());
  const at = [+q.x.toFixed(2), +(-q.y).toFixed(2)];
  if ($("map-mode").value === "sound" && !$("sound").hidden) {
    post("api/event", {kind: "sound", at, level: +$("sound-level").value});
    return;
  }
  const place = $("request-place"), value = at.join(",");
  let option = place.querySelector("option.clicked");
  if (!option) option = html("option", {class: "clicked"}, place);
  option.value = value;
  option.textContent = `point (${at[0]}, ${at[1]})`;
  place.value = value;
}

// ------------------------------------------------------------------ following the run
function onRecord(r) {
  run.t = Math.max(run.t, r.t);
  switch (r.type) {
    case "start": run.state = r.state; break;
    case "sample":
      run.state = r.state;
      run.motivations = r.motivations;
      run.samples.push({t: r.t, m: r.motivations});
      if (r.t >= run.liveT) {  // a page opened late draws the trail so far from the samples, then from live views
        run.belief = r.belief;
        if (mission.simulated) run.pose = r.pose;
        addTrail(r.pose, r.belief);
      }
      break;
    case "transition":
      run.state = r.to; run.lastTransition = [r.from, r.to];
      log(r.t, "transition", `${r.from} → ${r.to}  (${r.cause})`);
      break;
    case "exception": log(r.t, "exception", `exception ${r.name} in ${r.state}: ${r.target}`); break;
    case "say": log(r.t, "say", `“${r.text}”`); break;
    case "plan": run.plan = [r.start, ...r.waypoints]; break;
    case "operator": log(r.t, "operator", describe(r)); break;
    case "outcome": run.outcome = r.name; log(r.t, "outcome", `outcome ${r.name}`); break;
    case "fault": log(r.t, "fault", `fault (${r.kind}): ${r.detail}`); break;
    case "localized": log(r.t, "localized", `localized at (${r.belief[0]}, ${r.belief[1]})`); break;
    case "contact": log(r.t, "fault", `bumper contact in ${r.state} at (${r.pose[0]}, ${r.pose[1]})`); break;
    case "end":
      run.outcome = r.outcome; run.state = r.state; run.motivations = r.motivations; run.running = false;
      log(r.t, "end", `end: ${r.outcome}`);
      finished();
      break;
  }
  redraw();
}

function onLive(v) {
  run.t = Math.max(run.t, v.t);
  run.liveT = v.t;
  run.pose = v.pose; run.belief = v.belief; run.people = v.people; run.sounds = v.sounds;
  addTrail(v.pose, v.belief);
  redraw();
}

function addTrail(pose, belief) {
  for (const [trail, p] of [[run.trail, mission.simulated ? pose : null], [run.beliefTrail, belief]]) {
    if (!p) continue;
    const last = trail[trail.length - 1];
    if (!last || Math.hypot(p[0] - last[0], p[1] - last[1]) >= TRAIL_STEP) trail.push([p[0], p[1]]);
  }
}

function log(t, kind, text) {
  const list = $("log");
  const li = html("li", {class: kind, "data-type": kind}, list);
  html("span", {class: "t"}, li, t.toFixed(1));
  html("span", {class: "text"}, li, text);
  while (list.children.length > LOG_LINES) list.removeChild(list.firstChild);
  li.scrollIntoView({block: "nearest"});
}

function finished() {
  if (source) source.close();
  byTest("connection").textContent = "run over";
  for (const b of document.querySelectorAll(".controls button, .controls input, .clock button"))
    b.disabled = true;
}

function redraw() {
  if (drawing) return;
  drawing = true;
  requestAnimationFrame(() => { drawing = false; render(); });
}

function render() {
  byTest("time").textContent = `${run.t.toFixed(1)} s`;
  byTest("state").textContent = run.state || "-";
  byTest("outcome").textContent = run.outcome || "-";
  for (const g of document.querySelectorAll("#fsa .node")) g.classList.toggle("current", g.dataset.state === run.state);
  for (const g of document.querySelectorAll("#fsa .edge")) {
    const t = run.lastTransition;
    g.classList.toggle("taken", !!t && g.dataset.from === t[0] && g.dataset.to === t[1]);
  }
  for (const m of mission.motivations) {
    const v = run.motivations[m.name];
    if (v === undefined) continue;
    byTest(`motivation-${m.name}`).textContent = fmt(v);
    $(`fill-${m.name}`).style.width = `${100 * (v - m.range[0]) / (m.range[1] - m.range[0])}%`;
    const slider = byTest(`set-${m.name}`);
    if (document.activeElement !== slider) slider.value = v;  // the sliders follow the vector, but not under a hand
  }
  renderMap();
  renderSeries();
}

function renderMap() {
  const g = $("dynamic");
  g.replaceChildren();
  if (run.plan) {
    el("polyline", {points: run.plan.map(pt).join(" "), class: "plan"}, g);
    for (const w of run.plan.slice(1)) el("circle", {cx: w[0], cy: -w[1], r: 0.1, class: "waypoint"}, g);
  }
  if (run.trail.length > 1) el("polyline", {points: run.trail.map(pt).join(" "), class: "trail true"}, g);
  if (run.beliefTrail.length > 1) {
    el("polyline", {points: run.beliefTrail.map(pt).join(" "), class: "trail belief"}, g);
  }
  for (const p of run.people) {
    const pg = el("g", {class: "person", "data-testid": `person-${p.name}`}, g);
    el("circle", {cx: p.at[0], cy: -p.at[1], r: 0.25}, pg);
    el("text", {x: p.at[0] + 0.3, y: -p.at[1] + 0.1}, pg, p.name);
  }
  for (const s of run.sounds) {
    const fresh = s.ago !== null && s.ago < 2;
    const sg = el("g", {class: "sound" + (fresh ? " heard" : "")}, g);
    el("circle", {cx: s.at[0], cy: -s.at[1], r: 0.12}, sg);
    if (fresh) {
      const r = 0.2 + 0.12 * s.level * (1 + 2 * s.ago);  // a ring spreading out from the source, fading
      const ring = el("circle", {cx: s.at[0], cy: -s.at[1], r, class: "ring"}, sg);
      ring.style.opacity = String(Math.max(0, 1 - s.ago / 2));
    }
  }
  if (run.belief) robot(g, run.belief, "belief", "robot-belief");
  if (run.pose && mission.simulated) robot(g, run.pose, "true", "robot-pose");
}

function robot(parent, p, cls, testid) {
  const g = el("g", {class: `robot ${cls}`, "data-testid": testid,
                     "data-x": p[0], "data-y": p[1]}, parent);
  el("circle", {cx: p[0], cy: -p[1], r: 0.23}, g);
  el("line", {x1: p[0], y1: -p[1], x2: p[0] + 0.35 * Math.cos(p[2]), y2: -p[1] - 0.35 * Math.sin(p[2])}, g);
}

function renderSeries() {
  const svg = $("series"), W = 600, H = 170, top = 8, bottom = 18;
  svg.replaceChildren();
  const t1 = Math.max(run.t, WINDOW), t0 = t1 - WINDOW;
  const X = (t) => (W * (t - t0)) / WINDOW, Y = (u) => top + (H - top - bottom) * (1 - u);
  for (let s = Math.ceil(t0 / 60) * 60; s <= t1; s += 60) {
    el("line", {x1: X(s), x2: X(s), y1: top, y2: H - bottom, class: "grid"}, svg);
    el("text", {x: X(s) + 2, y: H - 5, class: "axis"}, svg, `${s} s`);
  }
  const shown = run.samples.filter((s) => s.t >= t0);
  mission.motivations.forEach((m, i) => {
    const color = COLORS[i % COLORS.length], span = m.range[1] - m.range[0];
    for (const th of m.thresholds) {
      const line = el("line", {x1: 0, x2: W, y1: Y((th - m.range[0]) / span), y2: Y((th - m.range[0]) / span),
                               class: "series-threshold"}, svg);
      line.style.stroke = color;
    }
    if (shown.length < 2) return;
    const points = shown.map((s) => `${X(s.t).toFixed(1)},${Y((s.m[m.name] - m.range[0]) / span).toFixed(1)}`);
    const line = el("polyline", {points: points.join(" "), class: "series-line"}, svg);
    line.style.stroke = color;
  });
}

// ------------------------------------------------------------------ start
async function start() {
  const r = await fetch("api/mission", {headers: auth});
  if (!r.ok) {
    byTest("connection").textContent = (await r.json().catch(() => ({}))).error || r.statusText;
    return;
  }
  mission = await r.json();
  $("mission").textContent = mission.mission;
  $("where").textContent = mission.simulated ? "simulation" : "robot";
  document.title = `${mission.mission}: missionctl console`;
  drawMap(); drawFsa(); drawMotivations(); drawControls();
  const state = await (await fetch("api/state", {headers: auth})).json();
  showClock(state.clock);
  source = new EventSource("api/stream" + (token ? "?token=" + encodeURIComponent(token) : ""));
  source.addEventListener("open", () => { if (run.running) byTest("connection").textContent = "live"; });
  source.addEventListener("error", () => { if (run.running) byTest("connection").textContent = "reconnecting"; });
  source.addEventListener("log", (e) => onRecord(JSON.parse(e.data)));
  source.addEventListener("live", (e) => onLive(JSON.parse(e.data)));
  render();
}

document.addEventListener("DOMContentLoaded", start);

// The skyroute page: the map, two clicks for the endpoints, and the API for plans, fronts and exports.
"use strict";

const ALPHAS = [1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2, 2.2, 2.5, 2.8, 3, 3.5, 4, 4.5, 5, 6, 7, 8, 9, 10,
  12, 14, 16, 18, 20, 25, 30, 35, 40, 50, 60, 70, 80, 90, 100, 150, 200, 500, "inf"];

const state = { info: null, map: null, source: null, destination: null, markers: [], path: null,
  frontLayer: null, lastPlan: null, lastRequest: null, planCount: 0, front: null, pending: 0 };
window.skyroute = state;

const $ = (id) => document.getElementById(id);

// Without a tile URL the map is drawn in its own metres (CRS.Simple: lat is y, north; lng is x, east). With one,
// on a map with a geo frame, it is drawn in its place on the Earth, and points go to the API as lat/lon.
let geo = false;

function toLatLng(x, y) {
  return L.latLng(y, x);
}

function fromLatLng(ll) {
  return geo ? { lat: ll.lat, lon: ll.lng } : { x_m: ll.lng, y_m: ll.lat };
}

function pointLatLng(p) {
  return geo ? L.latLng(p.lat, p.lon) : toLatLng(p.x_m, p.y_m);
}

function status(text) { $("status").textContent = text; }

async function api(path, body) {
  state.pending += 1;
  const t0 = performance.now();
  const timer = setInterval(() => status(`working… ${((performance.now() - t0) / 1000).toFixed(1)} s`), 200);
  try {
    const res = await fetch(path, { method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body) });
    const data = res.headers.get("content-type")?.includes("json") ? await res.json() : await res.text();
    if (!res.ok) throw new Error(data.detail || String(data));
    status("");
    return data;
  } catch (err) {
    status(err.message);
    throw err;
  } finally {
    clearInterval(timer);
    state.pending -= 1;
  }
}

function alphaValue() {
  return ALPHAS[Number($("alpha").value)];
}

function request() {
  const body = { source: state.source, destination: state.destination, model: $("model").value,
    algorithm: $("algorithm").value, alpha: alphaValue() };
  const bound = $("bound").value;
  if (bound) body[bound] = Number($("bound-value").value);
  return body;
}

function pointText(p) { return geo ? `${p.lat.toFixed(6)} ${p.lon.toFixed(6)}` : `${p.x_m.toFixed(0)} ${p.y_m.toFixed(0)}`; }

function setPoint(which, p) {
  state[which] = p;
  $(which === "source" ? "src" : "dst").value = pointText(p);
  const k = which === "source" ? 0 : 1;
  if (state.markers[k]) state.markers[k].remove();
  state.markers[k] = L.circleMarker(pointLatLng(p), { radius: 7, color: k ? "#0050ff" : "#00a000",
    fillOpacity: 0.9 }).addTo(state.map).bindTooltip(which);
}

async function replan() {
  if (!state.source || !state.destination) return;
  const body = request();
  state.lastRequest = body;
  const t = await api("/api/plan", body);
  state.lastPlan = t;
  state.planCount += 1;
  if (state.path) state.path.remove();
  const line = geo ? t.latlon.map(([a, b]) => L.latLng(a, b)) : t.waypoints_m.map(([x, y]) => toLatLng(x, y));
  state.path = L.polyline(line, { color: "#00e5ff", weight: 4 })
    .addTo(state.map);
  const m = t.metrics;
  const rows = [["length", `${m.length_m.toFixed(1)} m`], ["flight", `${m.flight_s.toFixed(1)} s`],
    ["outage", `${m.outage_m.toFixed(1)} m = ${m.outage_s.toFixed(1)} s`],
    ["longest outage", `${m.max_qod_s.toFixed(1)} s`], ["QOR", `${m.qor_pct.toFixed(1)} %`],
    ["max QOD", `${m.max_qod}`], ["cost", `${m.cost.toFixed(1)}`], ["states", `${m.n_states}`]];
  if (m.handovers !== null && m.handovers !== undefined) rows.push(["handovers", `${m.handovers}`]);
  $("metrics").tBodies[0].innerHTML = rows.map(([k, v]) => `<tr><td>${k}</td><td data-metric="${k}">${v}</td></tr>`)
    .join("");
  drawFront();
}

function drawFront() {
  const svg = $("front-chart");
  svg.innerHTML = "";
  if (!state.front || !state.front.length) return;
  const w = svg.width.baseVal.value, h = svg.height.baseVal.value, pad = 30;
  const pts = state.front;
  const xs = pts.map((p) => p.outage_s), ys = pts.map((p) => p.length_m);
  const cur = state.lastPlan ? state.lastPlan.metrics : null;
  if (cur) { xs.push(cur.outage_s); ys.push(cur.length_m); }
  const x0 = Math.min(...xs), x1 = Math.max(...xs) || 1, y0 = Math.min(...ys), y1 = Math.max(...ys);
  const sx = (v) => pad + (w - 2 * pad) * (x1 > x0 ? (v - x0) / (x1 - x0) : 0.5);
  const sy = (v) => h - pad - (h - 2 * pad) * (y1 > y0 ? (v - y0) / (y1 - y0) : 0.5);
  const ns = "http://www.w3.org/2000/svg";
  const add = (tag, attrs) => { const e = document.createElementNS(ns, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v); svg.appendChild(e); return e; };
  add("polyline", { points: pts.map((p) => `${sx(p.outage_s)},${sy(p.length_m)}`).join(" "), fill: "none",
    stroke: "#333" });
  for (const p of pts) add("circle", { cx: sx(p.outage_s), cy: sy(p.length_m), r: 3, fill: "#333" });
  if (cur) add("circle", { cx: sx(cur.outage_s), cy: sy(cur.length_m), r: 6, fill: "none", stroke: "#e00",
    "stroke-width": 2, id: "front-current" });
  add("text", { x: w / 2, y: h - 6, "text-anchor": "middle", "font-size": 11 }).textContent = "outage (s)";
  add("text", { x: 4, y: 12, "font-size": 11 }).textContent = "length (m)";
}

async function showFront() {
  if (!state.source || !state.destination) return;
  const res = await api("/api/pareto", { source: state.source, destination: state.destination });
  state.front = res.points;
  drawFront();
}

async function download(fmt) {
  if (!state.source || !state.destination) return;
  const res = await fetch("/api/export", { method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ ...request(), format: fmt }) });
  if (!res.ok) { status((await res.json()).detail); return; }
  const blob = await res.blob();
  const name = (res.headers.get("content-disposition") || "").match(/filename="([^"]+)"/)?.[1] || "flight";
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
}

function parsePoint(text) {
  const v = text.trim().split(/[\s,]+/).map(Number);
  if (v.length !== 2 || !v.every(Number.isFinite)) return null;
  return geo ? { lat: v[0], lon: v[1] } : { x_m: v[0], y_m: v[1] };
}

async function main() {
  const info = await (await fetch("/api/map")).json();
  state.info = info;
  $("map-name").textContent = info.name;
  const share = `${(100 * info.outage_share).toFixed(1)} % in outage`;
  $("legend").textContent = info.sinr_range_db
    ? `SINR ${info.sinr_range_db[0].toFixed(0)} to ${info.sinr_range_db[1].toFixed(0)} dB (dark to light); outage`
      + ` cells (below ${info.threshold_db} dB) tinted red, ${share}.`
    : `Outage cells in red, ${share}.`;
  const [x0, y0, x1, y1] = info.bounds_m;
  geo = Boolean(info.tile_url && info.bounds_latlon);
  $("src").placeholder = $("dst").placeholder = geo ? "lat lon" : "x y (m)";
  let map, bounds;
  if (geo) {
    const [south, west, north, east] = info.bounds_latlon;
    map = L.map("map", { zoomSnap: 0.25 });
    L.tileLayer(info.tile_url, { maxZoom: 20 }).addTo(map);
    bounds = L.latLngBounds(L.latLng(south, west), L.latLng(north, east));
  } else {
    map = L.map("map", { crs: L.CRS.Simple, minZoom: -6, maxZoom: 6, zoomSnap: 0.25, attributionControl: false });
    bounds = L.latLngBounds(toLatLng(x0, y0), toLatLng(x1, y1));
  }
  state.map = map;
  L.imageOverlay(info.image, bounds, { interactive: false, opacity: geo ? 0.7 : 1 }).addTo(map);
  map.fitBounds(bounds);
  for (const s of info.sites) {
    const at = geo ? L.latLng(s.lat, s.lon) : toLatLng(s.x_m, s.y_m);
    L.circleMarker(at, { radius: 5, color: "#fff", fillColor: "#e00", fillOpacity: 1 }).addTo(map).bindTooltip("site");
    if (geo) continue;
    for (const b of s.boresight_deg) {
      const r = 0.04 * Math.max(x1 - x0, y1 - y0), a = (b * Math.PI) / 180;
      L.polyline([toLatLng(s.x_m, s.y_m), toLatLng(s.x_m + r * Math.cos(a), s.y_m + r * Math.sin(a))],
        { color: "#fff", weight: 2 }).addTo(map);
    }
  }
  map.on("click", (e) => {
    const p = fromLatLng(e.latlng);
    if (!state.source || state.destination) {
      if (state.destination) { state.destination = null; if (state.markers[1]) state.markers[1].remove(); }
      setPoint("source", p);
      $("hint").textContent = "Now click the destination.";
    } else {
      setPoint("destination", p);
      $("hint").textContent = "Click again to start over.";
      state.front = null;
      replan();
    }
  });
  const alpha = $("alpha");
  const showAlpha = () => { $("alpha-value").textContent = String(alphaValue()); };
  alpha.addEventListener("input", () => { showAlpha(); replan(); });
  showAlpha();
  for (const id of ["model", "algorithm", "bound", "bound-value"]) $(id).addEventListener("change", replan);
  $("plan").addEventListener("click", () => {
    const s = parsePoint($("src").value), d = parsePoint($("dst").value);
    if (s) setPoint("source", s);
    if (d) setPoint("destination", d);
    replan();
  });
  $("front").addEventListener("click", showFront);
  for (const b of document.querySelectorAll("#downloads button")) b.addEventListener("click", () => download(b.dataset.format));
  state.ready = true;
}

main();

// The skyroute page: the map, two clicks for the endpoints, and the API for plans, fronts and exports.
"use strict";

const ALPHAS = [1, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.8, 2, 2.2, 2.5, 2.8, 3, 3.5, 4, 4.5, 5, 6, 7, 8, 9, 10,
  12, 14, 16, 18, 20, 25, 30, 35, 40, 50, 60, 70, 80, 90, 100, 150, 200, 500, "inf"];

const state = { info: null, map: null, source: null, destination: null, markers: [], path: null,
  frontLayer: null, lastPlan: null, lastRequest: null, planCount: 0, front: null, pending: 0, edited: {} };
window.skyroute = state;

const $ = (id) => document.getElementById(id);

// Without a tile URL the map is drawn in its own metres (CRS.Simple: lat is y, north; lng is x, east). With one,
// on a map with a geo frame, it is drawn in its place on the Earth, and points go to the API as lat/lon.
// A map with a frame (`framed`) shows lat/lon under the cursor and in the from/to fields either way.
let geo = false;
let framed = false;

// The lat/lon of the point (x, y) m of a framed map drawn in metres: bilinear in the grid that the API computes
// with the frame's own conversion (`latlon_grid`, GRID_STEPS + 1 points a side over the map's bounds).
function latlonOf(x, y) {
  const g = state.info.latlon_grid, n = g.length - 1, [x0, y0, x1, y1] = state.info.bounds_m;
  const u = Math.min(Math.max(((x - x0) / (x1 - x0)) * n, 0), n), v = Math.min(Math.max(((y - y0) / (y1 - y0)) * n, 0), n);
  const a = Math.min(Math.floor(u), n - 1), b = Math.min(Math.floor(v), n - 1), fu = u - a, fv = v - b;
  const at = (k) => (1 - fu) * (1 - fv) * g[a][b][k] + fu * (1 - fv) * g[a + 1][b][k] + (1 - fu) * fv * g[a][b + 1][k]
    + fu * fv * g[a + 1][b + 1][k];
  return { lat: at(0), lon: at(1) };
}

function latlonText(lat, lon) {
  return `${Math.abs(lat).toFixed(6)}° ${lat >= 0 ? "N" : "S"}, ${Math.abs(lon).toFixed(6)}° ${lon >= 0 ? "E" : "W"}`;
}

// What the cursor's readout says at a Leaflet point: lat/lon on a framed map (and metres when drawn in them).
function cursorText(ll) {
  if (geo) return latlonText(ll.lat, ll.lng);
  const metres = `x ${ll.lng.toFixed(0)} m, y ${ll.lat.toFixed(0)} m`;
  if (!framed) return metres;
  const p = latlonOf(ll.lng, ll.lat);
  return `${latlonText(p.lat, p.lon)} (${metres})`;
}

function toLatLng(x, y) {
  return L.latLng(y, x);
}

function fromLatLng(ll) {
  return geo ? { lat: ll.lat, lon: ll.lng } : { x_m: ll.lng, y_m: ll.lat };
}

function pointLatLng(p) {
  if (geo) return L.latLng(p.lat, p.lon);
  return p.x_m === undefined ? null : toLatLng(p.x_m, p.y_m);  // a typed lat/lon on a map drawn in metres: no place yet
}

function status(text) { $("status").textContent = text; }

// The rings of an obstacle in the coordinates the page draws in: lat/lon on the Earth, else metres (lat = y).
function ringsOf(b) {
  return geo ? b.rings_latlon : b.rings_m.map((r) => r.map(([x, y]) => [y, x]));
}

// Whether the Leaflet point `ll` lies in the rings (outer rings and holes, even-odd: a ray crosses an odd number).
function inRings(rings, ll) {
  let inside = false;
  for (const r of rings) {
    for (let k = 0, m = r.length - 1; k < r.length; m = k++) {
      const [ya, xa] = r[k], [yb, xb] = r[m];
      if ((ya > ll.lat) !== (yb > ll.lat) && ll.lng < xa + ((ll.lat - ya) * (xb - xa)) / (yb - ya)) inside = !inside;
    }
  }
  return inside;
}

// The obstacles (no-fly zones, buildings, blocked cells) that hold the Leaflet point `ll`.
function blockedAt(ll) {
  return state.info.blocked.filter((b) => inRings(ringsOf(b), ll));
}

function andList(words) {
  return words.length === 1 ? words[0] : `${words.slice(0, -1).join(", ")} and ${words[words.length - 1]}`;
}

// Each obstacle as a polygon of its cells' outline in its kind's colour; a zone named on it.
function drawBlocked(map) {
  for (const b of state.info.blocked) {
    const layer = L.polygon(ringsOf(b), { color: b.colour, weight: 2, fillColor: b.colour, fillOpacity: 0.3,
      interactive: false, className: `blocked blocked-${b.kind}` }).addTo(map);
    if (b.kind === "zone") layer.bindTooltip(b.name, { permanent: true, direction: "center", className: "zone-name" });
  }
}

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
  // With a bound the flight is the shortest within it: the model, algorithm and alpha do not apply.
  const body = { source: state.source, destination: state.destination };
  const bound = $("bound").value;
  if (bound) body[bound] = Number($("bound-value").value);
  else Object.assign(body, { model: $("model").value, algorithm: $("algorithm").value, alpha: alphaValue() });
  return body;
}

// A point as the from/to fields show it: lat lon on a framed map, x y in metres otherwise.
function pointText(p) {
  if (p.lat !== undefined) return `${p.lat.toFixed(6)} ${p.lon.toFixed(6)}`;
  if (framed) { const q = latlonOf(p.x_m, p.y_m); return `${q.lat.toFixed(6)} ${q.lon.toFixed(6)}`; }
  return `${p.x_m.toFixed(0)} ${p.y_m.toFixed(0)}`;
}

function placeMarker(k, at) {
  if (state.markers[k]) state.markers[k].remove();
  state.markers[k] = at ? L.circleMarker(at, { radius: 7, color: k ? "#0050ff" : "#00a000", fillOpacity: 0.9 })
    .addTo(state.map).bindTooltip(k ? "destination" : "source") : null;
}

function setPoint(which, p) {
  state[which] = p;
  const field = which === "source" ? "src" : "dst";
  $(field).value = pointText(p);
  state.edited[field] = false;
  placeMarker(which === "source" ? 0 : 1, pointLatLng(p));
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
  // A point typed as lat/lon on a map drawn in metres is marked where the flight starts or ends (its cell).
  if (!state.markers[0]) placeMarker(0, line[0]);
  if (!state.markers[1]) placeMarker(1, line[line.length - 1]);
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

// Round tick values over [lo, hi]: steps of 1, 2 or 5 times a power of ten, about `n` of them.
function niceTicks(lo, hi, n) {
  if (!(hi > lo)) { const pad = Math.abs(lo) * 0.05 || 1; lo -= pad; hi += pad; }
  const raw = (hi - lo) / n, mag = 10 ** Math.floor(Math.log10(raw));
  const step = mag * ([1, 2, 5, 10].find((m) => m * mag >= raw) || 10);
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(Number(v.toPrecision(12)));
  return { lo, hi, step, ticks };
}

function tickText(v, step) {
  return v.toFixed(Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
}

function drawFront() {
  const svg = $("front-chart");
  svg.innerHTML = "";
  const shown = Boolean(state.front && state.front.length);
  svg.toggleAttribute("hidden", !shown);  // no empty box before a front is asked for
  if (!shown) return;
  const w = svg.width.baseVal.value, h = svg.height.baseVal.value;
  const left = 48, right = 12, top = 20, bottom = 36;
  const pts = state.front;
  const xs = pts.map((p) => p.outage_s), ys = pts.map((p) => p.length_m);
  const cur = state.lastPlan ? state.lastPlan.metrics : null;
  if (cur) { xs.push(cur.outage_s); ys.push(cur.length_m); }
  const tx = niceTicks(Math.min(...xs), Math.max(...xs), 4), ty = niceTicks(Math.min(...ys), Math.max(...ys), 5);
  const sx = (v) => left + ((w - left - right) * (v - tx.lo)) / (tx.hi - tx.lo);
  const sy = (v) => h - bottom - ((h - top - bottom) * (v - ty.lo)) / (ty.hi - ty.lo);
  const ns = "http://www.w3.org/2000/svg";
  const add = (tag, attrs, text) => { const e = document.createElementNS(ns, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    svg.appendChild(e); return e; };
  add("line", { x1: left, y1: h - bottom, x2: w - right, y2: h - bottom, stroke: "#888" });
  add("line", { x1: left, y1: top, x2: left, y2: h - bottom, stroke: "#888" });
  for (const v of tx.ticks) {
    add("line", { x1: sx(v), y1: h - bottom, x2: sx(v), y2: h - bottom + 4, stroke: "#888" });
    add("text", { x: sx(v), y: h - bottom + 15, "text-anchor": "middle", "font-size": 10, class: "tick-x" },
      tickText(v, tx.step));
  }
  for (const v of ty.ticks) {
    add("line", { x1: left - 4, y1: sy(v), x2: left, y2: sy(v), stroke: "#888" });
    add("text", { x: left - 6, y: sy(v) + 3, "text-anchor": "end", "font-size": 10, class: "tick-y" },
      tickText(v, ty.step));
  }
  add("polyline", { points: pts.map((p) => `${sx(p.outage_s)},${sy(p.length_m)}`).join(" "), fill: "none",
    stroke: "#333" });
  for (const p of pts) add("circle", { cx: sx(p.outage_s), cy: sy(p.length_m), r: 3, fill: "#333" });
  if (cur) add("circle", { cx: sx(cur.outage_s), cy: sy(cur.length_m), r: 6, fill: "none", stroke: "#e00",
    "stroke-width": 2, id: "front-current" });
  add("text", { x: (left + w - right) / 2, y: h - 4, "text-anchor": "middle", "font-size": 11 }, "outage (s)");
  add("text", { x: 4, y: 12, "font-size": 11 }, "length (m)");
}

async function showFront() {
  if (!state.source || !state.destination) return;
  const res = await api("/api/pareto", { source: state.source, destination: state.destination });
  state.front = res.points;
  drawFront();
}

async function download(fmt) {
  if (!state.source || !state.destination) return;
  const options = { smooth: $("smooth").checked, takeoff: $("takeoff").checked, land: $("land").checked };
  if ($("alt").value !== "") options.alt_m = Number($("alt").value);
  const res = await fetch("/api/export", { method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ ...request(), ...options, format: fmt }) });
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
  return framed ? { lat: v[0], lon: v[1] } : { x_m: v[0], y_m: v[1] };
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
  const kinds = [...new Set(info.blocked.map((b) => b.key))];
  if (kinds.length) {
    const zones = info.blocked.filter((b) => b.kind === "zone").map((b) => b.name);
    $("legend").textContent += ` No flight enters the outlined cells (${kinds.join(", ")})`
      + (zones.length ? `: ${andList(zones)}.` : ".");
  }
  const [x0, y0, x1, y1] = info.bounds_m;
  geo = Boolean(info.tile_url && info.bounds_latlon);
  framed = Boolean(info.latlon_grid);
  $("src").placeholder = $("dst").placeholder = framed ? "lat lon" : "x y (m)";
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
  L.control.scale({ imperial: false, position: "bottomleft" }).addTo(map);  // metres in CRS.Simple too
  const cursor = L.control({ position: "bottomleft" });
  cursor.onAdd = () => { const d = L.DomUtil.create("div", "cursor-readout"); d.id = "cursor"; return d; };
  cursor.addTo(map);
  map.on("mousemove", (e) => { $("cursor").textContent = cursorText(e.latlng); });
  map.on("mouseout", () => { $("cursor").textContent = ""; });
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
  drawBlocked(map);
  map.on("click", (e) => {
    const which = !state.source || state.destination ? "source" : "destination";
    const blocked = blockedAt(e.latlng);
    if (blocked.length) {  // the API would refuse it: say so here, and keep the points set so far
      status(`The ${which} would lie in ${andList(blocked.map((b) => b.label))}, which no flight may enter: `
        + "click outside it.");
      return;
    }
    status("");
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
  // The bounds are the library's registry, as /api/map lists them: each with its unit.
  for (const b of info.bounds) {
    const option = document.createElement("option");
    option.value = b.name;
    option.textContent = `${b.help} (${b.unit})`;
    $("bound").append(option);
  }
  const showBound = () => {
    const b = info.bounds.find((x) => x.name === $("bound").value);
    $("bound-value-label").hidden = !b;
    $("bound-unit").textContent = b ? b.unit : "";
  };
  $("bound").addEventListener("change", showBound);
  showBound();
  for (const id of ["src", "dst"]) $(id).addEventListener("input", () => { state.edited[id] = true; });
  $("plan").addEventListener("click", () => {
    // Only a field the user typed in is read back: a clicked point keeps its exact metres.
    const s = state.edited.src && parsePoint($("src").value), d = state.edited.dst && parsePoint($("dst").value);
    if (s) setPoint("source", s);
    if (d) setPoint("destination", d);
    replan();
  });
  $("front").addEventListener("click", showFront);
  // The downloads the map supports are buttons; the others are off, and the note says how to turn them on. A
  // mission needs a flight height: the map's (in the box), or one typed in the box on a map without one.
  if (info.height_m !== null) $("alt").value = String(info.height_m);
  else $("alt").placeholder = "needed";
  const buttons = info.downloads.map((d) => {
    const b = document.createElement("button");
    b.textContent = d.label;
    b.dataset.format = d.format;
    b.addEventListener("click", () => download(d.format));
    $("downloads").appendChild(b);
    return [b, d];
  });
  const note = () => info.downloads_note || "Type a flight height in the height box for the mission downloads.";
  const enable = () => {
    const height = $("alt").value !== "";
    for (const [b, d] of buttons) {
      b.disabled = !d.available || (d.format !== "json" && !height);
      b.title = b.disabled ? note() : "";
    }
    $("downloads-note").textContent = buttons.some(([b]) => b.disabled) ? note() : "";
  };
  $("alt").addEventListener("input", enable);
  enable();
  state.ready = true;
}

main();

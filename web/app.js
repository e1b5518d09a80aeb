// Loadmaster live page: draws the lane graph and the fleet and shows what the server folded.
// The /events stream (live service or replay, the same shapes) carries a snapshot of every
// vehicle's view on connect, then each vehicle view that changed ({"t", "vehicle_view"}, shaped
// as /vehicles returns one vehicle: the core's phases, server/core/supervisor.py Phase), poses,
// and notices; the page folds no record itself. It polls /status and /orders, uploads truck
// orders and drives the replay clock.
// Pose updates are only stored when they arrive; each animation frame applies the newest pose
// per vehicle and interpolates towards it, so 50 vehicles at 10 Hz cost one redraw per frame.
"use strict";

const AGV = { length: 0.762, width: 0.635 };
const CAPACITY_COLOURS = ["#e6550d", "#fdae6b", "#74c476", "#31a354", "#006d2c"];
const PHASE_COLOURS = {
  parked: "#9aa0a6", to_pickup: "#1a73e8", loading: "#8e44ad", to_drop: "#1a73e8",
  unloading: "#8e44ad", homing: "#1a73e8", waiting_to_drop: "#f29900", held: "#d93025", lost: "#3c4043",
};
const PALLET_COLOURS = ["#f29900", "#188038", "#12b5cb", "#e52592", "#a142f4", "#795548"];
const STATION_STYLE = {
  loading: { colour: "#188038", shape: "square" },
  unloading: { colour: "#c5221f", shape: "diamond" },
  dock: { colour: "#1967d2", shape: "triangle" },
};

const $ = (id) => document.getElementById(id);

const app = {
  nodes: new Map(),
  lanes: new Map(),
  laneByEnds: new Map(), // "a|b" -> lane, both ways round, for drawing routes
  polygons: [], // {kind, rings: [[[x, y], ...], ...]}
  bounds: null,
  vehicles: new Map(),
  pending: new Map(), // vehicle id -> newest pose not yet applied
  view: { scale: 10, ox: 0, oy: 0, fitted: false, touched: false }, // touched: moved by hand
  mode: "live",
  clock: null,
  sliderBusy: false,
  dirty: true,
  listDirty: true,
  palletIndex: new Map(),
  hover: null,
  draws: 0, // redraws so far (one per animation frame at most)
};

// --- small helpers ------------------------------------------------------------------------
function fmt(value, digits = 1) {
  return typeof value === "number" && isFinite(value) ? value.toFixed(digits) : "–";
}

function palletColour(pallet) {
  if (!app.palletIndex.has(pallet)) app.palletIndex.set(pallet, app.palletIndex.size);
  return PALLET_COLOURS[app.palletIndex.get(pallet) % PALLET_COLOURS.length];
}

function vehicleHue(v) {
  return (v.index * 137.508 + 200) % 360; // golden angle: neighbours in the list differ most
}

function angleLerp(a, b, f) {
  let d = b - a;
  while (d > Math.PI) d -= 2 * Math.PI;
  while (d < -Math.PI) d += 2 * Math.PI;
  return a + d * f;
}

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (key === "class") node.className = value;
    else if (key === "style") node.style.cssText = value;
    else node.setAttribute(key, value);
  }
  for (const child of children) {
    if (child !== null && child !== undefined) node.append(child);
  }
  return node;
}

async function getJSON(path) {
  const response = await fetch(path, { headers: { Accept: "application/json" } });
  if (!response.ok) throw new Error(`${path}: HTTP ${response.status}`);
  return response.json();
}

// --- the map ------------------------------------------------------------------------------
function addPolygons(geometry, kind) {
  if (!geometry) return;
  if (geometry.type === "Polygon") app.polygons.push({ kind, rings: geometry.coordinates });
  else if (geometry.type === "MultiPolygon") {
    for (const rings of geometry.coordinates) app.polygons.push({ kind, rings });
  } else if (geometry.type === "GeometryCollection") {
    for (const part of geometry.geometries) addPolygons(part, kind);
  }
}

function loadLaneGraph(collection) {
  for (const feature of collection.features || []) {
    const p = feature.properties || {};
    const g = feature.geometry || {};
    if (g.type === "Point") {
      app.nodes.set(p.id, { ...p, x: g.coordinates[0], y: g.coordinates[1] });
    } else if (g.type === "LineString") {
      app.lanes.set(p.id, { ...p, points: g.coordinates });
      app.laneByEnds.set(`${p.from}|${p.to}`, app.lanes.get(p.id));
      app.laneByEnds.set(`${p.to}|${p.from}`, app.lanes.get(p.id));
    } else {
      addPolygons(g, p.kind || p.role || "obstacle");
    }
  }
  if (collection.floorplan) loadFloorplan(collection.floorplan);
}

function loadFloorplan(collection) {
  for (const feature of collection.features || []) {
    const p = feature.properties || {};
    addPolygons(feature.geometry, p.kind || p.role || "obstacle");
  }
}

function computeBounds() {
  let minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;
  const take = ([x, y]) => {
    minx = Math.min(minx, x); miny = Math.min(miny, y);
    maxx = Math.max(maxx, x); maxy = Math.max(maxy, y);
  };
  for (const n of app.nodes.values()) take([n.x, n.y]);
  for (const poly of app.polygons) if (poly.kind === "floor") poly.rings[0].forEach(take);
  if (!isFinite(minx)) for (const poly of app.polygons) poly.rings[0].forEach(take);
  app.bounds = isFinite(minx) ? { minx, miny, maxx, maxy } : { minx: 0, miny: 0, maxx: 10, maxy: 10 };
}

async function loadMap() {
  loadLaneGraph(await getJSON("/map"));
  if (!app.polygons.length) {
    try {
      loadFloorplan(await getJSON("/map/floorplan"));
    } catch (error) {
      console.warn("no floorplan", error);
    }
  }
  computeBounds();
  fitView();
  renderLegend();
}

// --- view: pan and zoom -------------------------------------------------------------------
const canvas = $("map");
const ctx = canvas.getContext("2d");

function resizeCanvas() {
  const ratio = window.devicePixelRatio || 1;
  const rect = canvas.getBoundingClientRect();
  canvas.width = Math.max(1, Math.round(rect.width * ratio));
  canvas.height = Math.max(1, Math.round(rect.height * ratio));
  if (!app.view.touched) fitView();
  app.dirty = true;
}

function fitView() {
  if (!app.bounds) return;
  const rect = canvas.getBoundingClientRect();
  if (rect.width < 2 || rect.height < 2) return;
  const { minx, miny, maxx, maxy } = app.bounds;
  const pad = 24;
  const labels = 70; // room on the right for station names
  const scale = Math.min((rect.width - 2 * pad - labels) / Math.max(maxx - minx, 1),
    (rect.height - 2 * pad) / Math.max(maxy - miny, 1));
  app.view.scale = Math.max(scale, 0.5);
  app.view.ox = (rect.width - labels) / 2 - ((minx + maxx) / 2) * app.view.scale;
  app.view.oy = rect.height / 2 + ((miny + maxy) / 2) * app.view.scale;
  app.view.fitted = true;
  app.dirty = true;
}

function zoomAt(factor, sx, sy) {
  const v = app.view;
  v.touched = true;
  const scale = Math.min(Math.max(v.scale * factor, 0.5), 800);
  const f = scale / v.scale;
  v.ox = sx - (sx - v.ox) * f;
  v.oy = sy - (sy - v.oy) * f;
  v.scale = scale;
  app.dirty = true;
}

function toScreen(x, y) {
  return [app.view.ox + x * app.view.scale, app.view.oy - y * app.view.scale];
}

function toWorld(sx, sy) {
  return [(sx - app.view.ox) / app.view.scale, (app.view.oy - sy) / app.view.scale];
}

const pointers = new Map();
let pinchStart = null;

canvas.addEventListener("pointerdown", (e) => {
  canvas.setPointerCapture(e.pointerId);
  pointers.set(e.pointerId, { x: e.offsetX, y: e.offsetY });
  canvas.classList.add("dragging");
  if (pointers.size === 2) {
    const [a, b] = [...pointers.values()];
    pinchStart = { d: Math.hypot(a.x - b.x, a.y - b.y), scale: app.view.scale };
  }
});
canvas.addEventListener("pointermove", (e) => {
  const last = pointers.get(e.pointerId);
  if (!last) {
    updateHover(e.offsetX, e.offsetY);
    return;
  }
  if (pointers.size === 1) {
    app.view.touched = true;
    app.view.ox += e.offsetX - last.x;
    app.view.oy += e.offsetY - last.y;
    app.dirty = true;
  }
  pointers.set(e.pointerId, { x: e.offsetX, y: e.offsetY });
  if (pointers.size === 2 && pinchStart) {
    const [a, b] = [...pointers.values()];
    const d = Math.hypot(a.x - b.x, a.y - b.y);
    const target = pinchStart.scale * (d / Math.max(pinchStart.d, 1));
    zoomAt(target / app.view.scale, (a.x + b.x) / 2, (a.y + b.y) / 2);
  }
});
function endPointer(e) {
  pointers.delete(e.pointerId);
  if (pointers.size < 2) pinchStart = null;
  if (pointers.size === 0) canvas.classList.remove("dragging");
}
canvas.addEventListener("pointerup", endPointer);
canvas.addEventListener("pointercancel", endPointer);
canvas.addEventListener("pointerleave", () => { app.hover = null; $("tooltip").hidden = true; });
canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  zoomAt(Math.exp(-e.deltaY * 0.0015), e.offsetX, e.offsetY);
}, { passive: false });
$("zoom-in").addEventListener("click", () => zoomAt(1.4, canvas.clientWidth / 2, canvas.clientHeight / 2));
$("zoom-out").addEventListener("click", () => zoomAt(1 / 1.4, canvas.clientWidth / 2, canvas.clientHeight / 2));
$("zoom-fit").addEventListener("click", () => { app.view.touched = false; fitView(); });
$("message").addEventListener("click", () => { $("message").hidden = true; });

function updateHover(sx, sy) {
  const [x, y] = toWorld(sx, sy);
  let best = null;
  let bestD = Math.max(0.8, 10 / app.view.scale);
  for (const v of app.vehicles.values()) {
    const d = Math.hypot(v.x - x, v.y - y);
    if (d < bestD) { best = v; bestD = d; }
  }
  const tip = $("tooltip");
  app.hover = best ? best.id : null;
  if (!best) { tip.hidden = true; return; }
  tip.replaceChildren(el("div", {},
    el("strong", {}, best.id), ` ${describeState(best)}`,
    best.mission ? el("div", {}, `mission ${best.mission}`) : null,
    best.held ? el("div", {}, `held: ${best.held}`) : null,
  ));
  tip.style.left = `${sx + 14}px`;
  tip.style.top = `${sy + 10}px`;
  tip.hidden = false;
}

// --- vehicle views, as the server folds them -------------------------------------------------
function vehicle(id) {
  let v = app.vehicles.get(id);
  if (!v) {
    v = {
      id, dock: null, index: app.vehicles.size, phase: "parked", held: null, mission: null,
      route: [], routeIndex: 0, grants: [], carrying: null, lost: false,
      x: 0, y: 0, h: 0, from: null, to: null, t0: 0, dur: 0, lastPose: 0, placed: false,
    };
    app.vehicles.set(id, v);
  }
  return v;
}

function placeAt(v, x, y, h) {
  v.x = x; v.y = y; v.h = h; v.from = null; v.to = null; v.placed = true;
}

function palletOfMission(mission) {
  if (!mission) return null;
  const parts = mission.split("/");
  return parts.length >= 3 ? parts[parts.length - 2] : null;
}

function advanceRoute(v, node) {
  const at = v.route.indexOf(node, v.routeIndex);
  if (at >= 0) v.routeIndex = at;
}

// One vehicle's view (an item of /vehicles); `place` puts it at the view's pose, which a view
// from the stream does only for a vehicle not drawn yet (poses come on their own).
function applyVehicleView(item, place) {
  const v = vehicle(item.id);
  v.dock = item.dock ?? v.dock;
  v.phase = item.phase || "parked";
  v.held = item.held ?? null;
  v.mission = item.mission ?? null;
  v.route = item.route || [];
  v.routeIndex = 0;
  v.grants = item.grants || [];
  const last = v.grants[v.grants.length - 1];
  if (last && last.to) advanceRoute(v, last.to);
  v.carrying = item.carrying ?? null;
  v.lost = Boolean(item.lost);
  const pose = item.pose;
  if (pose && (place || !v.placed)) placeAt(v, pose.x, pose.y, pose.theta ?? 0);
  app.dirty = true;
  app.listDirty = true;
}

function applyVehicleList(list) {
  for (const item of list) applyVehicleView(item, true);
  const seen = new Set(list.map((item) => item.id));
  for (const id of [...app.vehicles.keys()]) if (!seen.has(id)) app.vehicles.delete(id);
  app.pending.clear();
}

// notices after which the orders panel asks /orders again (it also polls)
const ORDER_NOTICES = new Set(["OrderAdded", "OrderCompleted", "OrderWithdrawn", "Delivered"]);

function handleRecord(record) {
  if (record.type === "pose") {
    app.pending.set(record.vehicle, [record.x, record.y, record.theta]);
    return;
  }
  if (record.poses) {
    for (const [id, pose] of Object.entries(record.poses)) app.pending.set(id, pose);
    return;
  }
  if (record.snapshot) {
    applyVehicleList(record.snapshot.vehicles || []);
    scheduleOrders();
    return;
  }
  if (record.vehicle_view) {
    applyVehicleView(record.vehicle_view, false);
    return;
  }
  if (record.vehicle_gone) {
    app.vehicles.delete(record.vehicle_gone);
    app.pending.delete(record.vehicle_gone);
    app.dirty = true;
    app.listDirty = true;
    return;
  }
  if (record.clock) {
    showClock(record.clock);
    return;
  }
  if (ORDER_NOTICES.has(record.event || record.output || record.type)) scheduleOrders();
}

function applyPendingPoses(now) {
  if (!app.pending.size) return;
  for (const [id, pose] of app.pending) {
    const v = vehicle(id);
    const [x, y, h] = pose;
    if (!v.placed) {
      placeAt(v, x, y, h ?? 0);
    } else {
      current(v, now);
      v.from = { x: v.x, y: v.y, h: v.h };
      v.to = { x, y, h: h ?? v.h };
      v.dur = Math.min(Math.max(now - (v.lastPose || now - 100), 40), 1000);
      v.t0 = now;
    }
    v.lastPose = now;
  }
  app.pending.clear();
  app.dirty = true;
}

function current(v, now) {
  if (!v.to) return false;
  const f = Math.min(1, (now - v.t0) / Math.max(v.dur, 1));
  v.x = v.from.x + (v.to.x - v.from.x) * f;
  v.y = v.from.y + (v.to.y - v.from.y) * f;
  v.h = angleLerp(v.from.h, v.to.h, f);
  if (f >= 1) { v.from = null; v.to = null; }
  return true;
}

// --- drawing --------------------------------------------------------------------------------
function pathOf(points) {
  ctx.beginPath();
  points.forEach(([x, y], i) => {
    const [sx, sy] = toScreen(x, y);
    if (i === 0) ctx.moveTo(sx, sy); else ctx.lineTo(sx, sy);
  });
}

function drawPolygons() {
  const floors = app.polygons.filter((p) => p.kind === "floor");
  const solids = app.polygons.filter((p) => p.kind !== "floor");
  for (const [list, fill, stroke] of [[floors, "#fbfbf8", "#5f6368"], [solids, "#a7a9ac", "#80868b"]]) {
    for (const poly of list) {
      ctx.beginPath();
      for (const ring of poly.rings) {
        ring.forEach(([x, y], i) => {
          const [sx, sy] = toScreen(x, y);
          if (i === 0) ctx.moveTo(sx, sy); else ctx.lineTo(sx, sy);
        });
        ctx.closePath();
      }
      ctx.fillStyle = fill;
      ctx.strokeStyle = stroke;
      ctx.lineWidth = 1;
      ctx.fill("evenodd");
      ctx.stroke();
    }
  }
}

function drawLanes() {
  const width = Math.max(2, 0.18 * app.view.scale);
  ctx.lineCap = "round";
  ctx.lineJoin = "round";
  for (const lane of app.lanes.values()) {
    const cap = Math.max(1, lane.capacity || 1);
    ctx.strokeStyle = CAPACITY_COLOURS[Math.min(cap, CAPACITY_COLOURS.length) - 1];
    ctx.lineWidth = width;
    pathOf(lane.points);
    ctx.stroke();
  }
}

function routePoints(v) {
  const points = [];
  for (let i = Math.max(v.routeIndex, 0); i < v.route.length; i++) {
    const node = app.nodes.get(v.route[i]);
    if (!node) continue;
    if (i > v.routeIndex) {
      const prev = v.route[i - 1];
      const lane = app.laneByEnds.get(`${prev}|${node.id}`);
      if (lane) {
        const pts = lane.from === prev ? lane.points : [...lane.points].reverse();
        points.push(...pts.slice(1));
        continue;
      }
    }
    points.push([node.x, node.y]);
  }
  return points;
}

function drawRoutesAndReservations() {
  const scale = app.view.scale;
  for (const v of app.vehicles.values()) {
    const hue = vehicleHue(v);
    for (const grant of v.grants) {
      const lane = app.lanes.get(grant.lane);
      if (!lane) continue;
      ctx.strokeStyle = `hsla(${hue}, 80%, 45%, 0.55)`;
      ctx.lineWidth = Math.max(6, 0.6 * scale);
      pathOf(lane.points);
      ctx.stroke();
    }
    if (v.route.length > 1) {
      ctx.setLineDash([6, 5]);
      ctx.strokeStyle = `hsl(${hue}, 70%, 40%)`;
      ctx.lineWidth = 1.5;
      pathOf(routePoints(v));
      ctx.stroke();
      ctx.setLineDash([]);
    }
  }
}

function drawStations() {
  const scale = app.view.scale;
  ctx.font = "12px system-ui, sans-serif";
  ctx.textBaseline = "middle";
  for (const node of app.nodes.values()) {
    const [sx, sy] = toScreen(node.x, node.y);
    const style = STATION_STYLE[node.kind];
    if (!style) {
      ctx.fillStyle = "#5f6368";
      ctx.beginPath();
      ctx.arc(sx, sy, Math.max(1.5, 0.12 * scale), 0, 2 * Math.PI);
      ctx.fill();
      continue;
    }
    const r = Math.max(5, 0.35 * scale);
    ctx.fillStyle = style.colour;
    ctx.beginPath();
    if (style.shape === "square") ctx.rect(sx - r, sy - r, 2 * r, 2 * r);
    else if (style.shape === "diamond") {
      ctx.moveTo(sx, sy - r); ctx.lineTo(sx + r, sy); ctx.lineTo(sx, sy + r); ctx.lineTo(sx - r, sy);
    } else {
      ctx.moveTo(sx, sy - r); ctx.lineTo(sx + r, sy + r); ctx.lineTo(sx - r, sy + r);
    }
    ctx.closePath();
    ctx.globalAlpha = 0.35;
    ctx.fill();
    ctx.globalAlpha = 1;
    ctx.strokeStyle = style.colour;
    ctx.lineWidth = 1.5;
    ctx.stroke();
    if (scale < 12) continue; // names would overlap; zoom in to read them
    const label = node.name || node.id;
    const text = node.pallet && node.kind === "loading" ? `${label} (${node.pallet})` : label;
    ctx.lineWidth = 3;
    ctx.strokeStyle = "rgba(255,255,255,0.9)";
    ctx.strokeText(text, sx + r + 3, sy);
    ctx.fillStyle = "#202124";
    ctx.fillText(text, sx + r + 3, sy);
  }
}

function stateColour(v) {
  if (v.lost) return PHASE_COLOURS.lost;
  if (v.held) return PHASE_COLOURS.held;
  return PHASE_COLOURS[v.phase] || PHASE_COLOURS.to_pickup;
}

function drawVehicles() {
  const scale = app.view.scale;
  const length = Math.max(AGV.length * scale, 8);
  const width = Math.max(AGV.width * scale, 6.5);
  ctx.font = "bold 11px system-ui, sans-serif";
  ctx.textBaseline = "bottom";
  for (const v of app.vehicles.values()) {
    const [sx, sy] = toScreen(v.x, v.y);
    ctx.save();
    ctx.translate(sx, sy);
    ctx.rotate(-v.h);
    ctx.fillStyle = stateColour(v);
    ctx.strokeStyle = v.id === app.hover ? "#000" : "#202124";
    ctx.lineWidth = v.id === app.hover ? 2.5 : 1;
    ctx.fillRect(-length / 2, -width / 2, length, width);
    ctx.strokeRect(-length / 2, -width / 2, length, width);
    if (v.carrying) {
      ctx.fillStyle = palletColour(v.carrying);
      ctx.fillRect(-length * 0.32, -width * 0.32, length * 0.5, width * 0.64);
    }
    ctx.fillStyle = "#fff";
    ctx.beginPath();
    ctx.moveTo(length / 2 - 1, 0);
    ctx.lineTo(length / 2 - Math.min(length * 0.3, 8), -width * 0.3);
    ctx.lineTo(length / 2 - Math.min(length * 0.3, 8), width * 0.3);
    ctx.closePath();
    ctx.fill();
    ctx.restore();
    if (scale > 6 || v.id === app.hover) {
      ctx.fillStyle = "#202124";
      ctx.fillText(v.id, sx - ctx.measureText(v.id).width / 2, sy - width / 2 - 3);
    }
  }
}

function draw(now) {
  applyPendingPoses(now);
  let moving = false;
  for (const v of app.vehicles.values()) moving = current(v, now) || moving;
  if (app.dirty || moving) {
    const ratio = window.devicePixelRatio || 1;
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    drawPolygons();
    drawLanes();
    drawRoutesAndReservations();
    drawStations();
    drawVehicles();
    app.dirty = false;
    app.draws += 1;
  }
  requestAnimationFrame(draw);
}

// --- panels ---------------------------------------------------------------------------------
function describeState(v) {
  if (v.lost) return "lost";
  const state = v.held ? "held" : v.phase.replace("_", " ");
  return v.carrying ? `${state}, carrying ${v.carrying}` : state;
}

function renderVehicleList() {
  if (!app.listDirty) return;
  app.listDirty = false;
  const items = [...app.vehicles.values()].sort((a, b) => a.id.localeCompare(b.id, undefined, { numeric: true }));
  $("vehicles").replaceChildren(...items.map((v) => el("li", {
    "data-vehicle": v.id, "data-phase": v.phase, "data-held": v.held ? "yes" : "no",
    "data-mission": v.mission || "", style: `border-left-color:hsl(${vehicleHue(v)}, 70%, 45%)`,
  },
    el("span", { class: "dot", style: `background:${stateColour(v)}` }),
    el("strong", {}, v.id),
    el("span", { class: "state" }, describeState(v)),
    v.mission ? el("span", { class: "state mono" }, ` ${v.mission}`) : null,
    v.held ? el("div", { class: "reason" }, `held: ${v.held}`) : null,
  )));
}

function renderLegend() {
  const entries = [
    ["parked", PHASE_COLOURS.parked], ["driving", PHASE_COLOURS.to_pickup], ["held", PHASE_COLOURS.held],
    ["loading/unloading", PHASE_COLOURS.loading],
    ...[...app.nodes.values()].filter((n) => n.kind === "loading" && n.pallet)
      .map((n) => n.pallet).sort().map((p) => [`pallet ${p}`, palletColour(p)]),
    ...CAPACITY_COLOURS.map((c, i) => [`lane cap ${i + 1}${i === CAPACITY_COLOURS.length - 1 ? "+" : ""}`, c]),
  ];
  $("legend").replaceChildren(...entries.map(([label, c]) => el("span", { style: `--c:${c}` }, label)));
}

function renderMetrics(s) {
  const delivered = s.pallets_delivered ?? s.delivered;
  const ordered = s.pallets_ordered ?? s.ordered;
  const elapsed = s.sim_s ?? s.elapsed_s ?? s.t;
  const rows = [
    ["Distance", `${fmt(s.distance_m)} m`],
    ["Elapsed time", `${fmt(elapsed)} s`],
    ["Last delivery", `${fmt(s.makespan_s)} s`],
    ["Pallets", `${delivered ?? "–"} / ${ordered ?? "–"}`],
    ["Idle", `${fmt(s.idle_pct)} %`],
    ["Waiting", `${fmt(s.waiting_pct)} %`],
  ];
  $("metrics").replaceChildren(...rows.flatMap(([k, v]) => [el("dt", {}, k), el("dd", { "data-metric": k }, v)]));
}

function missionsOf(o) {
  return (o.missions || []).flat().filter((m) => !(o.withdrawn || []).includes(m));
}

function normaliseOrders(data) {
  const list = Array.isArray(data) ? data : (data.orders || []);
  return list.map((o) => {
    const id = o.id ?? o.order_id ?? "?";
    const missions = missionsOf(o);
    const loaded = o.loaded || [];
    const done = new Set(loaded.map((d) => d.mission));
    const inFlight = o.in_flight || [...app.vehicles.values()]
      .filter((v) => v.mission && v.mission.startsWith(`${id}/`) && !done.has(v.mission))
      .map((v) => ({ vehicle: v.id, mission: v.mission, carrying: Boolean(v.carrying) }));
    const stops = (o.stops || []).map((stop) => ({
      ...stop,
      pallets: missions.filter((m) => m.split("/").at(-3) === `s${stop.stop}`).map(palletOfMission),
    }));
    const ordered = stops.reduce((n, stop) => n + (stop.ordered ?? stop.pallets.length), 0);
    return { id, truck: o.truck ?? null, stops, loaded, inFlight, ordered, state: o.state || "" };
  });
}

function stopLabel(stop) {
  const counts = {};
  for (const p of stop.pallets) counts[p] = (counts[p] || 0) + 1;
  const what = Object.entries(counts).map(([p, n]) => `${n}×${p}`).join(", ");
  const progress = stop.ordered !== undefined ? ` (${stop.delivered ?? 0}/${stop.ordered} loaded)` : "";
  return `${what || "–"}${progress}`;
}

function renderOrders(data) {
  const orders = normaliseOrders(data);
  if (!orders.length) {
    $("orders").replaceChildren(el("p", { class: "muted" }, "No orders yet."));
    return;
  }
  $("orders").replaceChildren(...orders.map((o) => el("div", { class: "order", "data-order": o.id },
    el("h3", {}, el("span", {}, o.truck ? `${o.id} → ${o.truck}` : o.id),
      el("span", { class: o.state === "completed" ? "done" : "muted" },
        o.state === "completed" ? "done" : `${o.loaded.length} / ${o.ordered} loaded`)),
    ...o.stops.map((s) => el("div", { class: "stop" }, `stop ${s.stop ?? "?"}: ${stopLabel(s)}`)),
    o.loaded.length ? el("div", { class: "chips" }, ...o.loaded.map((d, i) =>
      el("span", { class: "chip loaded", title: d.mission || "" },
        `${d.sequence ?? i + 1}. ${d.pallet ?? palletOfMission(d.mission) ?? "?"} (stop ${d.stop ?? "?"})`))) : null,
    o.inFlight.length ? el("div", { class: "chips" }, ...o.inFlight.map((f) =>
      el("span", { class: "chip flight", title: f.mission || "" },
        `${f.vehicle}: ${palletOfMission(f.mission) ?? f.mission}${f.carrying ? " on board" : " to fetch"}`))) : null,
  )));
}

let ordersTimer = null;
function scheduleOrders() {
  if (ordersTimer) return;
  ordersTimer = setTimeout(async () => {
    ordersTimer = null;
    await refreshOrders();
  }, 200);
}

async function refreshOrders() {
  try {
    renderOrders(await getJSON("/orders"));
  } catch (error) {
    console.warn(error);
  }
}

async function refreshStatus() {
  try {
    const status = await getJSON("/status");
    renderMetrics(status);
    setMode(status.mode === "replay" ? "replay" : "live");
  } catch (error) {
    setMode("offline");
  }
}

function setMode(mode) {
  const badge = $("mode");
  badge.textContent = mode;
  badge.className = `badge ${mode}`;
  if (mode !== "offline") app.mode = mode;
  $("replay").hidden = app.mode !== "replay";
  $("upload-label").hidden = app.mode === "replay";
}

// --- replay controls ------------------------------------------------------------------------
function showClock(clock) {
  app.clock = clock;
  const running = clock.playing && clock.t < clock.end_s;
  $("play").textContent = running ? "Pause" : "Play";
  $("play").dataset.playing = String(clock.playing);
  const slider = $("slider");
  slider.max = String(clock.end_s);
  if (!app.sliderBusy) slider.value = String(clock.t);
  $("clock").textContent = `${fmt(clock.t)} / ${fmt(clock.end_s)} s`;
  const speed = $("speed");
  if (document.activeElement !== speed) speed.value = String(clock.speed);
}

async function control(body) {
  const response = await fetch("/replay", {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body),
  });
  if (response.ok) showClock(await response.json());
}

$("play").addEventListener("click", () => control({ playing: $("play").textContent === "Play" }));
$("speed").addEventListener("change", (e) => control({ speed: Number(e.target.value) }));
$("slider").addEventListener("input", () => { app.sliderBusy = true; });
$("slider").addEventListener("change", async (e) => {
  await control({ t: Number(e.target.value) });
  app.sliderBusy = false;
});

// --- uploading truck orders -----------------------------------------------------------------
function contentTypeOf(file, text) {
  const name = file.name.toLowerCase();
  if (name.endsWith(".xml")) return "application/xml";
  if (name.endsWith(".json")) return "application/json";
  if (file.type) return file.type;
  return text.trimStart().startsWith("<") ? "application/xml" : "application/json";
}

function showMessage(text, isError, detail = null) {
  const box = $("message");
  box.className = isError ? "message error" : "message";
  box.replaceChildren(el("span", {}, text), ...(detail ? [el("pre", {}, detail)] : []));
  box.hidden = false;
  clearTimeout(showMessage.timer);
  if (!isError) showMessage.timer = setTimeout(() => { box.hidden = true; }, 8000);
}

function problemText(problem) {
  const errors = problem.errors || problem.invalid_params;
  const lines = Array.isArray(errors)
    ? errors.map((e) => (typeof e === "string" ? e : e.detail || e.message || e.msg || JSON.stringify(e)))
    : [];
  return { text: problem.detail || problem.title || "the server refused the file", detail: lines.join("\n") || null };
}

async function uploadFile(file) {
  const text = await file.text();
  const type = contentTypeOf(file, text);
  let response;
  try {
    response = await fetch("/orders", { method: "POST", headers: { "Content-Type": type }, body: text });
  } catch (error) {
    showMessage(`${file.name}: could not reach the server`, true);
    return;
  }
  let body = null;
  try { body = await response.json(); } catch (error) { body = null; }
  if (response.ok) {
    const id = body && (body.order_id || body.id);
    showMessage(`${file.name}: order ${id ?? ""} accepted`, false);
    scheduleOrders();
  } else {
    const { text: reason, detail } = problemText(body || {});
    showMessage(`${file.name}: ${reason}`, true, detail);
  }
}

$("upload").addEventListener("change", (e) => {
  const file = e.target.files[0];
  if (file) uploadFile(file);
  e.target.value = "";
});
let dragDepth = 0;
window.addEventListener("dragenter", (e) => {
  e.preventDefault();
  dragDepth += 1;
  if (app.mode !== "replay") $("drop-hint").hidden = false;
});
window.addEventListener("dragleave", () => {
  dragDepth = Math.max(0, dragDepth - 1);
  if (!dragDepth) $("drop-hint").hidden = true;
});
window.addEventListener("dragover", (e) => e.preventDefault());
window.addEventListener("drop", (e) => {
  e.preventDefault();
  dragDepth = 0;
  $("drop-hint").hidden = true;
  const file = e.dataTransfer && e.dataTransfer.files[0];
  if (file && app.mode !== "replay") uploadFile(file);
});

// --- start ------------------------------------------------------------------------------------
function connectEvents() {
  const source = new EventSource("/events");
  const receive = (message) => {
    let record;
    try { record = JSON.parse(message.data); } catch (error) { return; }
    if (Array.isArray(record)) record.forEach(handleRecord); else handleRecord(record);
  };
  source.onmessage = receive;
  // the live service names each event after its record type (`event: pose`, `event: Hold`);
  // every (re)connection starts with a snapshot, so nothing missed while away is kept
  for (const type of ["snapshot", "vehicle_view", "vehicle_gone", "pose", ...ORDER_NOTICES]) {
    source.addEventListener(type, receive);
  }
  source.onopen = () => setMode(app.mode);
  source.onerror = () => setMode("offline");
}

async function start() {
  renderLegend();
  new ResizeObserver(resizeCanvas).observe(canvas);
  await refreshStatus();
  try {
    await loadMap();
  } catch (error) {
    showMessage(`could not load the map: ${error.message}`, true);
  }
  await refreshOrders();
  connectEvents();
  setInterval(refreshStatus, 1000);
  setInterval(refreshOrders, 3000);
  setInterval(renderVehicleList, 250);
  requestAnimationFrame(draw);
}

app.receive = handleRecord;
window.loadmaster = app; // for the console and the browser tests
start();

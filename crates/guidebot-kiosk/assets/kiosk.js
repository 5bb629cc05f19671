// The kiosk page: destinations, the live map and the robot's state from the server's stream.
// Plain JavaScript, no build step. Everything shown comes from the server: the page never
// decides that the robot arrived.
"use strict";

const $ = (id) => document.getElementById(id);
let venue = null;
let status = null;
// A view the visitor chose over the one the phase implies ("choose another place").
let chosenView = null;
let retries = 0;
// Whether the state stream is open: the trip buttons work only while it is.
let connected = false;
const LOST = "Connection to the robot lost — reconnecting…";
// The buttons that start a trip.
const TRIP_BUTTONS = ".destination, #choose-home, #next, #arrival-home, #failure-home";

async function api(method, path, body) {
  const options = { method, headers: {} };
  // The server takes a POST only as JSON (so another site's plain form cannot drive the robot).
  if (method === "POST") options.headers["Content-Type"] = "application/json";
  if (body !== undefined) options.body = JSON.stringify(body);
  const response = await fetch(path, options);
  const data = await response.json().catch(() => ({ error: "the server's answer was not JSON" }));
  if (!response.ok) throw new Error(data.error || response.statusText);
  return data;
}

function notice(text) {
  const el = $("notice");
  el.textContent = text || "";
  el.hidden = !text;
}

async function act(method, path, body) {
  notice("");
  try {
    const next = await api(method, path, body);
    chosenView = null;
    update(next);
  } catch (e) {
    notice(e.message);
  }
}

const goTo = (id) => act("POST", "/api/goto", { id });
const goHome = () => act("POST", "/api/home");
const stop = () => act("POST", "/api/stop");

function renderDestinations() {
  const list = $("destinations");
  list.replaceChildren();
  venue.destinations.forEach((d, i) => {
    const button = document.createElement("button");
    button.type = "button";
    button.className = "destination";
    button.dataset.id = d.id;
    const number = document.createElement("span");
    number.className = "number";
    number.textContent = String(i + 1);
    const name = document.createElement("span");
    name.textContent = d.name;
    button.append(number, name);
    button.addEventListener("click", () => goTo(d.id));
    list.append(button);
  });
}

async function loadVenue() {
  venue = await api("GET", "/api/venue");
  $("venue-name").textContent = venue.name;
  document.title = venue.name + " — guide robot";
  renderDestinations();
  draw();
}

function destinationById(id) {
  return venue && venue.destinations.find((d) => d.id === id);
}

function viewFor(s) {
  if (s.phase === "going") return "going";
  if (chosenView) return chosenView;
  if (s.failed) return "failure";
  if (s.phase === "arrived" && s.destination !== "home") return "arrival";
  return "choose";
}

function show(view) {
  for (const v of ["choose", "going", "arrival", "failure"]) $(v).hidden = v !== view;
}

function update(s) {
  status = s;
  document.body.dataset.phase = s.phase;
  document.body.classList.toggle("failed", !!s.failed);
  document.body.classList.toggle("waiting", !!s.someone_in_the_way);
  // Only a change is written, so a screen reader announces each new state once.
  setStatus(connected ? s.message : LOST);
  const going = s.phase === "going";
  if (going) chosenView = null;
  const view = viewFor(s);
  show(view);
  enableTrips(!going);
  for (const b of document.querySelectorAll(".destination")) {
    b.setAttribute("aria-current", s.at === b.dataset.id ? "location" : "false");
  }
  $("choose-home").hidden = s.at === "home" || going;
  $("progress").hidden = !going;
  $("progress-fill").style.width = Math.round(100 * (s.progress || 0)) + "%";
  if (going) {
    $("going-name").textContent = s.destination_name || "";
    $("going-eta").textContent = s.someone_in_the_way
      ? "Someone is in the way — the robot waits for them."
      : s.eta_text || "";
  }
  if (view === "arrival") showArrival(s);
  if (view === "failure") $("failure-message").textContent = s.message;
  draw();
}

function setStatus(text) {
  const el = $("status");
  if (el.textContent !== text) el.textContent = text;
}

// The trip buttons work while connected and, for `allowed`, otherwise not.
function enableTrips(allowed) {
  for (const b of document.querySelectorAll(TRIP_BUTTONS)) b.disabled = !(allowed && connected);
}

function showArrival(s) {
  const d = destinationById(s.destination);
  if (!d) return;
  $("arrival-name").textContent = d.name;
  $("arrival-description").textContent = d.description;
  const image = $("arrival-image");
  if (d.image) {
    if (image.getAttribute("src") !== d.image) image.src = d.image;
    image.alt = d.name;
    image.hidden = false;
  } else {
    image.hidden = true;
  }
  const i = venue.destinations.indexOf(d);
  const next = venue.destinations[(i + 1) % venue.destinations.length];
  const button = $("next");
  button.hidden = next === d;
  button.textContent = "Next: " + next.name;
  button.dataset.id = next.id;
}

function connect() {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const socket = new WebSocket(scheme + "://" + location.host + "/api/stream");
  socket.onopen = () => {
    retries = 0;
    connected = true;
    $("connection").hidden = true;
    // The server may have restarted with another venue.
    loadVenue().catch((e) => notice(e.message));
  };
  socket.onmessage = (event) => {
    try {
      update(JSON.parse(event.data));
    } catch (e) {
      notice("A bad message from the robot: " + e.message);
    }
  };
  socket.onclose = () => {
    connected = false;
    $("connection").hidden = false;
    document.body.dataset.phase = "disconnected";
    setStatus(LOST);
    enableTrips(false);
    const delay = Math.min(5000, 500 * 2 ** retries++);
    setTimeout(connect, delay);
  };
}

// The map: the venue's walls and exhibits, the places, the robot, its path and the people.
function draw() {
  const canvas = $("map");
  if (!venue || !canvas.clientWidth) return;
  const ratio = window.devicePixelRatio || 1;
  const width = canvas.clientWidth;
  const height = canvas.clientHeight;
  if (canvas.width !== Math.round(width * ratio) || canvas.height !== Math.round(height * ratio)) {
    canvas.width = Math.round(width * ratio);
    canvas.height = Math.round(height * ratio);
  }
  const g = canvas.getContext("2d");
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  g.clearRect(0, 0, width, height);
  const [x0, y0] = venue.bounds.min;
  const [x1, y1] = venue.bounds.max;
  const scale = Math.min(width / (x1 - x0), height / (y1 - y0));
  const ox = (width - scale * (x1 - x0)) / 2;
  const oy = (height - scale * (y1 - y0)) / 2;
  const px = (x) => ox + (x - x0) * scale;
  const py = (y) => oy + (y1 - y) * scale;
  g.fillStyle = "#fffdf8";
  g.fillRect(px(x0), py(y1), (x1 - x0) * scale, (y1 - y0) * scale);
  g.lineCap = "butt";
  for (const o of venue.obstacles) drawObstacle(g, o, px, py, scale);
  const line = (points, style, width, dash) => {
    if (points.length < 2) return;
    g.strokeStyle = style;
    g.lineWidth = width;
    g.setLineDash(dash || []);
    g.lineJoin = "round";
    g.beginPath();
    points.forEach(([x, y], i) => (i ? g.lineTo(px(x), py(y)) : g.moveTo(px(x), py(y))));
    g.stroke();
    g.setLineDash([]);
  };
  const s = status;
  // The route ahead: from the robot through the points it has still to reach.
  if (s && s.phase === "going" && s.route.length) {
    line([[s.x, s.y], ...s.route], "rgba(31,95,191,0.45)", 3, [8, 8]);
  }
  if (s) line(s.path, "#1f5fbf", 4);
  const home = venue.home;
  g.fillStyle = "#2e7d32";
  g.fillRect(px(home.x) - 10, py(home.y) - 10, 20, 20);
  label(g, "Home", px(home.x), py(home.y) + 26, "#2e7d32");
  const target = s && s.destination;
  venue.destinations.forEach((d, i) => {
    const [x, y] = d.position;
    const current = target === d.id;
    g.beginPath();
    g.arc(px(x), py(y), current ? 16 : 13, 0, 2 * Math.PI);
    g.fillStyle = current ? "#f59e0b" : "#1f5fbf";
    g.fill();
    g.lineWidth = 3;
    g.strokeStyle = "#fff";
    g.stroke();
    g.fillStyle = "#fff";
    g.font = "bold 15px system-ui, sans-serif";
    g.textAlign = "center";
    g.textBaseline = "middle";
    g.fillText(String(i + 1), px(x), py(y) + 1);
  });
  if (!s) return;
  for (const [x, y, r] of s.people) {
    g.beginPath();
    g.arc(px(x), py(y), Math.max(6, r * scale), 0, 2 * Math.PI);
    g.fillStyle = "#e8833a";
    g.fill();
    g.lineWidth = 2;
    g.strokeStyle = "#8a4a17";
    g.stroke();
  }
  drawRobot(g, s, px, py, scale);
}

function label(g, text, x, y, color) {
  g.font = "bold 15px system-ui, sans-serif";
  g.textAlign = "center";
  g.textBaseline = "middle";
  g.lineWidth = 4;
  g.strokeStyle = "#fff";
  g.strokeText(text, x, y);
  g.fillStyle = color;
  g.fillText(text, x, y);
}

function drawObstacle(g, o, px, py, scale) {
  g.fillStyle = "#8d7b68";
  g.strokeStyle = "#3d3a36";
  switch (o.kind) {
    case "wall":
      g.lineWidth = Math.max(3, o.thickness * scale);
      g.beginPath();
      g.moveTo(px(o.from[0]), py(o.from[1]));
      g.lineTo(px(o.to[0]), py(o.to[1]));
      g.stroke();
      break;
    case "box": {
      g.save();
      g.translate(px(o.centre[0]), py(o.centre[1]));
      g.rotate(-(o.heading || 0));
      g.fillRect((-o.size[0] / 2) * scale, (-o.size[1] / 2) * scale, o.size[0] * scale, o.size[1] * scale);
      g.restore();
      break;
    }
    case "circle":
      g.beginPath();
      g.arc(px(o.centre[0]), py(o.centre[1]), o.radius * scale, 0, 2 * Math.PI);
      g.fill();
      break;
    case "polygon":
      g.beginPath();
      o.points.forEach(([x, y], i) => (i ? g.lineTo(px(x), py(y)) : g.moveTo(px(x), py(y))));
      g.closePath();
      g.fill();
      break;
  }
}

function drawRobot(g, s, px, py, scale) {
  const length = Math.max(16, venue.robot.length * scale);
  const width = Math.max(14, venue.robot.width * scale);
  g.save();
  g.translate(px(s.x), py(s.y));
  g.rotate(-s.heading);
  g.fillStyle = "#1f5fbf";
  g.strokeStyle = "#fff";
  g.lineWidth = 3;
  g.beginPath();
  g.rect(-length / 2, -width / 2, length, width);
  g.fill();
  g.stroke();
  g.fillStyle = "#fff";
  g.beginPath();
  g.moveTo(length / 2 - 2, 0);
  g.lineTo(-length / 6, -width / 3);
  g.lineTo(-length / 6, width / 3);
  g.closePath();
  g.fill();
  g.restore();
}

$("stop").addEventListener("click", stop);
$("choose-home").addEventListener("click", goHome);
$("arrival-home").addEventListener("click", goHome);
$("failure-home").addEventListener("click", goHome);
$("next").addEventListener("click", () => goTo($("next").dataset.id));
for (const id of ["another", "failure-another"]) {
  $(id).addEventListener("click", () => {
    chosenView = "choose";
    if (status) update(status);
    const first = document.querySelector(".destination");
    if (first) first.focus();
  });
}
document.addEventListener("keydown", (event) => {
  if (event.key === "Escape") stop();
});
window.addEventListener("resize", draw);
connect();

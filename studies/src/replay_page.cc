// The page of replay.html (replay.h): HTML, CSS and the viewer's script
// around three.js and its OrbitControls (Debian's libjs-three, inlined by
// ReplayHtml) and the run's data. Runs from the file system: no network, no
// server, no module loader.
#include "replay.h"

namespace mobman {

// The placeholders are replaced in this order, each once: @@TITLE@@,
// @@THREE@@, @@ORBIT@@, @@DATA@@.
const char* const kReplayPage = R"PAGE(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>mobman replay: @@TITLE@@</title>
<style>
html, body { margin: 0; height: 100%; font: 13px/1.35 sans-serif; color: #222; }
body { display: flex; }
#view { flex: 1; position: relative; overflow: hidden; }
#view canvas { display: block; }
#bar { position: absolute; left: 0; right: 0; bottom: 0; padding: 6px 10px;
       background: rgba(255, 255, 255, 0.88); border-top: 1px solid #bbb; }
#bar button, #bar select { font: inherit; }
#slider { width: 55%; vertical-align: middle; }
#timeline { position: relative; height: 16px; margin-top: 4px; background: #eee; }
.ev { position: absolute; top: 0; width: 3px; height: 16px; cursor: pointer; }
#panel { width: 330px; overflow: auto; padding: 8px 12px; border-left: 1px solid #bbb;
         background: #fafafa; }
#panel h2 { font-size: 14px; margin: 10px 0 4px; }
#panel table { border-collapse: collapse; width: 100%; }
#panel td { padding: 1px 4px; vertical-align: top; }
#panel td.n { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #161; } .fail { color: #a11; font-weight: bold; }
#legend { position: absolute; left: 8px; top: 6px; background: rgba(255,255,255,0.8);
          padding: 3px 6px; }
</style></head>
<body>
<div id="view"><div id="legend"></div>
<div id="bar">
<button id="play">Play</button>
<input id="slider" type="range" min="0" max="10000" value="0" step="1">
<span id="clock"></span>
&nbsp;speed <select id="speed"><option>0.25</option><option>0.5</option><option selected>1</option>
<option>2</option><option>4</option><option>8</option><option>16</option></select>
&nbsp;<label><input type="checkbox" id="follow"> follow the robot</label>
<div id="timeline" title="events"></div>
</div></div>
<div id="panel"></div>
<script>@@THREE@@</script>
<script>@@ORBIT@@</script>
<script type="application/json" id="data">@@DATA@@</script>
<script>
"use strict";
window.addEventListener("error", function (e) {  // said on the page, not a blank canvas
  const d = document.createElement("div");
  d.id = "error";
  d.style.cssText = "position:absolute;left:20px;top:40px;right:20px;padding:12px;background:#fee;border:1px solid #a11;color:#a11;font-weight:bold";
  d.textContent = "replay.html cannot show this run: " + e.message + " (rewrite it with mobman view RUN_DIR --force)";
  document.getElementById("view").appendChild(d);
});
(function () {
const D = JSON.parse(document.getElementById("data").textContent);
if (!D.records || D.records.length < 2) throw new Error("the run has fewer than 2 records");
const col = {};
D.columns.forEach(function (c, k) { col[c] = k; });
const R = D.records, N = R.length, T0 = R[0][0], T1 = R[N - 1][0];
const view = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: false });  // 60 fps in software GL too
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.insertBefore(renderer.domElement, view.firstChild);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf2f4f7);
const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 500);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 0.9));
const sun = new THREE.DirectionalLight(0xffffff, 0.6);
sun.position.set(5, -8, 12);
scene.add(sun);
function mat(color, opacity) {
  const m = new THREE.MeshLambertMaterial({ color: color });
  if (opacity !== undefined) { m.transparent = true; m.opacity = opacity; }
  return m;
}
function prism(polygon, height, material) {  // a polygon (x, y) extruded up
  const s = new THREE.Shape();
  polygon.forEach(function (p, k) { if (k === 0) s.moveTo(p[0], p[1]); else s.lineTo(p[0], p[1]); });
  const g = new THREE.ExtrudeGeometry(s, { depth: height, bevelEnabled: false });
  return new THREE.Mesh(g, material);
}
function line(points, color, z) {
  const g = new THREE.Geometry();
  points.forEach(function (p) { g.vertices.push(new THREE.Vector3(p[0], p[1], z)); });
  return new THREE.Line(g, new THREE.LineBasicMaterial({ color: color }));
}
// The static world (scene.json): the floor, the walls, the arm obstacles.
const S = D.scene, b = S.bounds;
const floor = new THREE.Mesh(new THREE.PlaneGeometry(b[2] - b[0], b[3] - b[1]), mat(0xffffff));
floor.position.set((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, 0);
scene.add(floor);
const grid = new THREE.GridHelper(Math.max(b[2] - b[0], b[3] - b[1]), Math.ceil(Math.max(b[2] - b[0], b[3] - b[1])), 0xcccccc, 0xe2e2e2);
grid.rotation.x = Math.PI / 2;
grid.position.set((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, 0.001);
scene.add(grid);
(S.obstacles || []).forEach(function (o) { scene.add(prism(o.polygon, D.wall_height, mat(0x9aa3ad))); });
(S.arm_obstacles || []).forEach(function (o) {
  const m = new THREE.Mesh(new THREE.BoxGeometry(o.box.size[0], o.box.size[1], o.box.size[2]), mat(0xd08a2c, 0.8));
  m.position.set(o.box.center[0], o.box.center[1], o.box.center[2]);
  m.rotation.z = o.box.yaw || 0;
  scene.add(m);
});
const movers = (S.moving || []).map(function (o) {
  const m = prism(o.footprint, D.wall_height * 0.8, mat(0x5b8bd0, 0.85));
  scene.add(m);
  return { mesh: m, poses: o.poses };
});
// The route's edges (blocked ones red) and the path driven.
(S.edges_used || []).forEach(function (e) {
  const a = S.roadmap_nodes.find(function (n) { return n.index === e.a; });
  const c = S.roadmap_nodes.find(function (n) { return n.index === e.b; });
  if (a && c) scene.add(line([a.pose, c.pose], e.blocked ? 0xcc2222 : 0x2a9d3a, 0.01));
});
(S.roadmap_nodes || []).forEach(function (n) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(0.06, 12, 8), mat(0x2a9d3a));
  m.position.set(n.pose[0], n.pose[1], 0.06);
  scene.add(m);
});
const path = [];
for (let k = 0; k < N; k += Math.max(1, Math.floor(N / 4000))) path.push([R[k][col.x], R[k][col.y]]);
scene.add(line(path, 0x3355aa, 0.02));
// The robot from its URDF: a group per link, a rotating group per joint.
const links = {}, movable = [];
D.robot.links.forEach(function (l) { links[l.name] = new THREE.Group(); });
const root = links[D.robot.root];
scene.add(root);
const armMat = mat(0xe07b39), bodyMat = mat(0x6b7d8f), wheelMat = mat(0x333333);
const shaped = {};  // links drawn from their URDF geometry
D.robot.links.forEach(function (l) {
  if (l.box) {
    const m = new THREE.Mesh(new THREE.BoxGeometry(l.box.size[0], l.box.size[1], l.box.size[2]), bodyMat);
    m.position.fromArray(l.box.xyz);
    m.quaternion.set(l.box.quat[1], l.box.quat[2], l.box.quat[3], l.box.quat[0]);
    links[l.name].add(m);
  }
  if (l.cylinder) {  // URDF's cylinder axis is its z, three.js's its y
    const c = l.cylinder, wheel = D.robot.wheel_joints.some(function (w) {
      return D.robot.joints.some(function (j) { return j.name === w && j.child === l.name; });
    });
    const m = new THREE.Mesh(new THREE.CylinderGeometry(c.radius, c.radius, c.length, 24),
                             wheel ? wheelMat : D.robot.arm_links.indexOf(l.name) >= 0 ? armMat : bodyMat);
    m.position.fromArray(c.xyz);
    m.quaternion.set(c.quat[1], c.quat[2], c.quat[3], c.quat[0]);
    m.quaternion.multiply(new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(1, 0, 0), Math.PI / 2));
    links[l.name].add(m);
    shaped[l.name] = true;
  }
});
function segment(group, to, radius, material) {  // a cylinder from the origin to `to`
  const v = new THREE.Vector3().fromArray(to), len = v.length();
  if (len < 1e-6) return;
  const m = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, len, 16), material);
  m.position.copy(v).multiplyScalar(0.5);
  m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), v.clone().normalize());
  group.add(m);
}
D.robot.joints.forEach(function (j) {
  const frame = new THREE.Group();
  frame.position.fromArray(j.xyz);
  frame.quaternion.set(j.quat[1], j.quat[2], j.quat[3], j.quat[0]);
  const turn = new THREE.Group();
  frame.add(turn);
  turn.add(links[j.child]);
  links[j.parent].add(frame);
  const column = col[j.name];
  if (D.robot.wheel_joints.indexOf(j.name) >= 0) {
    if (!shaped[j.child]) {  // no URDF geometry: the actuation file's radius
      const w = new THREE.Mesh(new THREE.CylinderGeometry(D.robot.wheel_radius, D.robot.wheel_radius, 0.04, 24), wheelMat);
      w.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3().fromArray(j.axis));
      links[j.child].add(w);
    }
  } else if (D.robot.arm_links.indexOf(j.parent) >= 0 && j.type !== "fixed" && !shaped[j.parent]) {
    segment(links[j.parent], j.xyz, D.robot.link_radius, armMat);
  }
  if (column !== undefined) movable.push({ group: turn, axis: new THREE.Vector3().fromArray(j.axis), column: column });
});
if (D.robot.payload) {
  const hand = links[D.robot.payload.link];
  if (hand) {
    if (!shaped[D.robot.payload.link]) segment(hand, D.robot.payload.xyz, D.robot.link_radius * 0.7, armMat);
    const p = new THREE.Mesh(new THREE.SphereGeometry(0.035, 12, 8), mat(0x7a3fb0));
    p.position.fromArray(D.robot.payload.xyz);
    hand.add(p);
  }
}
// The timeline's events and the side panel.
const timeline = document.getElementById("timeline");
const kindColor = { route: "#2a9d3a", node_reached: "#3355aa", left_certified_envelope: "#d08a2c" };
D.events.forEach(function (e) {
  const d = document.createElement("div");
  d.className = "ev";
  d.style.left = (100 * (e[0] - T0) / Math.max(1e-9, T1 - T0)) + "%";
  d.style.background = kindColor[e[1]] || "#aa2222";
  d.title = "t = " + e[0].toFixed(2) + " s: " + e[1] + (e[2] ? " " + e[2] : "") + (e[3] ? " (" + e[3] + ")" : "");
  d.onclick = function () { seek(e[0]); };
  timeline.appendChild(d);
});
function esc(s) { return String(s).replace(/[&<>"]/g, function (c) { return "&#" + c.charCodeAt(0) + ";"; }); }
const sm = D.summary;
let head = "<h2>" + esc(D.title) + "</h2><table>" +
  "<tr><td>status</td><td>" + esc(sm.status) + "</td></tr>" +
  "<tr><td>goal</td><td>" + (sm.reached_goal ? "reached at t = " + Number(sm.time_to_goal).toFixed(1) + " s" : "not reached") + "</td></tr>" +
  "<tr><td>collisions</td><td>" + esc(sm.collisions) + "</td></tr></table><h2>paper checks</h2><table>";
Object.keys(sm.paper_checks || {}).forEach(function (k) {
  const c = sm.paper_checks[k];
  head += "<tr><td class='" + (c.pass ? "pass'>pass" : "fail'>FAIL") + "</td><td title='" + esc(c.criterion || "") + "'>" + esc(k) + "<br><small>" + esc(c.paper || "") + "</small></td></tr>";
});
head += "</table><h2>at the current time</h2>";
const panel = document.getElementById("panel");
panel.innerHTML = head + "<table id='now'></table>";
const now = document.getElementById("now");
document.getElementById("legend").textContent = "drag: orbit, wheel: zoom, right drag: pan; " + N + " records, " + T0.toFixed(1) + "-" + T1.toFixed(1) + " s";
// Time, interpolation, drawing.
let t = T0, playing = false, last = null, frames = 0;
function index(time) {  // the last record at or before time
  let lo = 0, hi = N - 1;
  if (time <= R[0][0]) return 0;
  if (time >= R[hi][0]) return hi;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (R[mid][0] <= time) lo = mid; else hi = mid; }
  return lo;
}
function value(k, f, c) {  // column c at record k + fraction f (angles unwrapped)
  const a = R[k][c];
  if (f <= 0 || k + 1 >= N) return a;
  let d = R[k + 1][c] - a;
  if (c === col.theta) d = Math.atan2(Math.sin(d), Math.cos(d));
  return a + f * d;
}
function moverPose(poses, time) {
  if (!poses.length) return null;
  let k = 0;
  while (k + 1 < poses.length && poses[k + 1][0] <= time) ++k;
  const p = poses[k];
  if (k + 1 >= poses.length) return p;
  const q = poses[k + 1], f = Math.min(1, Math.max(0, (time - p[0]) / (q[0] - p[0])));
  return [time, p[1] + f * (q[1] - p[1]), p[2] + f * (q[2] - p[2]), p[3] + f * (q[3] - p[3])];
}
const slider = document.getElementById("slider"), clock = document.getElementById("clock");
const shown = D.shown.map(function (s) { return { label: s[0], column: col[s[1]], scale: s[2], unit: s[3] }; });
let panelAt = -1;
function draw() {
  const k = index(t), f = k + 1 < N ? (t - R[k][0]) / (R[k + 1][0] - R[k][0]) : 0;
  const x = value(k, f, col.x), y = value(k, f, col.y), th = value(k, f, col.theta);
  const before = root.position.clone();
  root.position.set(x, y, 0);
  root.rotation.set(0, 0, th);
  movable.forEach(function (m) { m.group.quaternion.setFromAxisAngle(m.axis, value(k, f, m.column)); });
  movers.forEach(function (m) {
    const p = moverPose(m.poses, t);
    if (p) { m.mesh.position.set(p[1], p[2], 0); m.mesh.rotation.z = p[3]; }
  });
  if (document.getElementById("follow").checked) {
    const d = root.position.clone().sub(before);
    camera.position.add(d);
    controls.target.copy(root.position);
  }
  slider.value = Math.round(10000 * (t - T0) / Math.max(1e-9, T1 - T0));
  clock.textContent = "t = " + t.toFixed(2) + " / " + T1.toFixed(1) + " s";
  if (k !== panelAt) {  // the numbers of the record itself, never interpolated
    panelAt = k;
    let html = "<tr><td>record t</td><td class='n'>" + R[k][0].toFixed(3) + " s</td></tr>";
    shown.forEach(function (s) {
      html += "<tr><td>" + esc(s.label) + "</td><td class='n'>" + (R[k][s.column] * s.scale).toFixed(3) + " " + s.unit + "</td></tr>";
    });
    now.innerHTML = html;
  }
  renderer.render(scene, camera);
  ++frames;
}
function seek(time) { t = Math.min(T1, Math.max(T0, time)); draw(); }
function tick(ms) {
  if (!playing) { last = null; return; }
  if (last !== null) {
    t += (ms - last) / 1000 * Number(document.getElementById("speed").value);
    if (t >= T1) { t = T1; playing = false; document.getElementById("play").textContent = "Play"; }
  }
  last = ms;
  draw();
  requestAnimationFrame(tick);
}
document.getElementById("play").onclick = function () {
  playing = !playing;
  if (playing && t >= T1) t = T0;
  this.textContent = playing ? "Pause" : "Play";
  if (playing) requestAnimationFrame(tick);
};
slider.oninput = function () { seek(T0 + (T1 - T0) * slider.value / 10000); };
const controls = new THREE.OrbitControls(camera, renderer.domElement);
camera.position.set(R[0][col.x] - 4, R[0][col.y] - 6, 5);
controls.target.set(R[0][col.x], R[0][col.y], 0.5);
controls.update();
controls.addEventListener("change", function () { if (!playing) renderer.render(scene, camera); });
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  draw();
}
window.addEventListener("resize", resize);
resize();
// Drawn again in the first 3 s: what is drawn before the browser's
// compositor is ready is never shown (a black canvas until the first
// interaction; one start in five of headless Chromium with software GL here,
// ready after 0.5-1.5 s: tests/browser).
[250, 750, 1500, 3000].forEach(function (ms) { setTimeout(function () { if (!playing) draw(); }, ms); });
// Where an object is drawn: its bounding box's corners projected onto the
// canvas, [left, top, right, bottom] in CSS pixels of the canvas.
function screenBox(object) {
  const b = new THREE.Box3().setFromObject(object), r = renderer.domElement.getBoundingClientRect();
  const box = [Infinity, Infinity, -Infinity, -Infinity];
  for (let i = 0; i < 8; ++i) {
    const p = new THREE.Vector3(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y,
                                i & 4 ? b.max.z : b.min.z).project(camera);
    const sx = (p.x + 1) / 2 * r.width, sy = (1 - p.y) / 2 * r.height;
    box[0] = Math.min(box[0], sx); box[1] = Math.min(box[1], sy);
    box[2] = Math.max(box[2], sx); box[3] = Math.max(box[3], sy);
  }
  return box;
}
// For the tests and the benchmark driving the page: how long it took to
// load, frames drawn, and where the robot and the moving obstacles are drawn.
window.mobmanReplay = { loadedMs: performance.now(), frames: function () { return frames; },
                        play: function () { if (!playing) document.getElementById("play").click(); },
                        seek: seek, time: function () { return t; },
                        robotBox: function () { return screenBox(root); },
                        moverBoxes: function () { return movers.map(function (m) { return screenBox(m.mesh); }); } };
})();
</script>
</body></html>
)PAGE";

}  // namespace mobman

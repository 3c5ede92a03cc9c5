// The aarsim viewer's page: draws the frames the viewer pushes over its WebSocket
// (services/viewer/scene.h documents them) with three.js. Positions come in NED [m]; the
// scene uses three's y-up axes: (north, east, down) -> (x = north, y = -down, z = east),
// a proper rotation, so body axes keep their handedness.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const state = {
  frames: 0, last: null, connected: false, camera: 'behind', frame: 'drogue',
  worldOrigin: null, history: [], historyFor: null, seekT: null,
};
window.aarViewer = state;  // for the browser tests and the curious

const toV = (p) => new THREE.Vector3(p[0], -p[2], p[1]);
const ok = (p) => Array.isArray(p) && p.every((x) => typeof x === 'number');

// Body axes (x nose, y right wing, z down) in NED from roll, pitch, yaw (3-2-1).
function bodyAxes(e) {
  const [f, t, s] = e;
  const cf = Math.cos(f), sf = Math.sin(f), ct = Math.cos(t), st = Math.sin(t), cs = Math.cos(s), ss = Math.sin(s);
  return [
    [ct * cs, ct * ss, -st],
    [sf * st * cs - cf * ss, sf * st * ss + cf * cs, sf * ct],
    [cf * st * cs + sf * ss, cf * st * ss - sf * cs, cf * ct],
  ];
}
function place(obj, pNed, euler, origin) {
  const [x, y, z] = bodyAxes(euler).map(toV);
  obj.matrix.makeBasis(x, y, z);
  obj.matrix.setPosition(toV(pNed).sub(origin));
  obj.matrixWorldNeedsUpdate = true;
}

// ---- the 3D scene -------------------------------------------------------------------
const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x8fb4d8);
scene.fog = new THREE.Fog(0x8fb4d8, 150, 900);
const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 3000);
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
scene.add(new THREE.HemisphereLight(0xeef4ff, 0x445566, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-50, 120, 80);
scene.add(sun);

// Drogue frame: its axes at its origin (x forward: red, y right: green, z down: blue), a
// grid in the horizontal plane 20 m below.
const frameAxes = new THREE.Group();
for (const [d, c] of [[[3, 0, 0], 0xd03030], [[0, 3, 0], 0x30b030], [[0, 0, 3], 0x3050d0]]) {
  const g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), toV(d)]);
  frameAxes.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: c })));
}
scene.add(frameAxes);
const grid = new THREE.GridHelper(400, 80, 0x55708a, 0x6d8aa5);
grid.position.y = -20;
scene.add(grid);

const mat = (c) => new THREE.MeshStandardMaterial({ color: c, roughness: 0.6, metalness: 0.2 });
// A simple aircraft in body axes (x nose, y right, z down): fuselage, wing, tail.
function aircraft(length, span, color) {
  const g = new THREE.Group();
  g.matrixAutoUpdate = false;
  const m = mat(color);
  const body = new THREE.Mesh(new THREE.CylinderGeometry(length * 0.05, length * 0.04, length, 16), m);
  body.geometry.rotateZ(Math.PI / 2);  // along x
  g.add(body);
  // In the group's local frame x is the nose, y the right wing, z down (the basis maps them).
  const wing = new THREE.Mesh(new THREE.BoxGeometry(length * 0.18, span, length * 0.02), m);
  g.add(wing);
  const tail = new THREE.Mesh(new THREE.BoxGeometry(length * 0.1, span * 0.35, length * 0.015), m);
  tail.position.x = -length * 0.45;
  g.add(tail);
  const fin = new THREE.Mesh(new THREE.BoxGeometry(length * 0.1, length * 0.012, length * 0.12), m);
  fin.position.set(-length * 0.45, 0, -length * 0.06);
  g.add(fin);
  return g;
}
const tanker = aircraft(41, 39.9, 0xb8bec6);
tanker.visible = false;
scene.add(tanker);

const drogues = new Map();
function drogue(id) {
  if (drogues.has(id)) return drogues.get(id);
  const hose = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x222222 }));
  const nodes = new THREE.InstancedMesh(new THREE.SphereGeometry(0.06, 8, 6), mat(0x333333), 128);
  const basket = new THREE.Mesh(new THREE.ConeGeometry(0.35, 0.6, 24, 1, true), mat(0xe0e0e0));
  basket.material.side = THREE.DoubleSide;
  basket.geometry.rotateZ(Math.PI / 2);  // opening aft (-x, towards the receiver)
  const rc = new THREE.Mesh(new THREE.RingGeometry(0.19, 0.21, 48), new THREE.MeshBasicMaterial({ color: 0x20c060, side: THREE.DoubleSide }));
  rc.geometry.rotateY(Math.PI / 2);  // in the drogue frame's y-z plane
  const d = { hose, nodes, basket, rc };
  scene.add(hose, nodes, basket, rc);
  drogues.set(id, d);
  return d;
}

const colors = [0x2f6fd0, 0xd07a2f, 0x8a3fc0, 0x2fa08a, 0xc03f5a, 0x6a8a2f];
const receivers = new Map();
function receiver(id) {
  if (receivers.has(id)) return receivers.get(id);
  const color = colors[(id - 1 + colors.length) % colors.length];
  const body = aircraft(15, 9.1, color);
  const probeLine = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x111111 }));
  const tip = new THREE.Mesh(new THREE.SphereGeometry(0.08, 12, 8), mat(0xffd020));
  const r = { body, probeLine, tip, color };
  scene.add(body, probeLine, tip);
  receivers.set(id, r);
  return r;
}

// ---- cameras ------------------------------------------------------------------------
let focus = new THREE.Vector3();
let cameraPlaced = false;
function placeCamera() {
  const f = state.last;
  const r = f && f.receivers.find((x) => ok(x.p));
  const d = f && f.drogues[0];
  const o = origin();
  const at = d && ok(d.p) ? toV(d.p).sub(o) : new THREE.Vector3();
  const rp = r ? toV(r.p).sub(o) : at.clone().add(new THREE.Vector3(-10, 0, 0));
  if (state.camera === 'behind') camera.position.copy(rp).add(new THREE.Vector3(-20, 4, 3));
  else if (state.camera === 'side') camera.position.copy(at.clone().add(rp).multiplyScalar(0.5)).add(new THREE.Vector3(0, 2, 28));
  else camera.position.copy(at.clone().add(rp).multiplyScalar(0.5)).add(new THREE.Vector3(0, 40, 0.01));
  controls.target.copy(at.clone().add(rp).multiplyScalar(0.5));
  if (state.camera === 'behind') controls.target.copy(at);
  focus = controls.target.clone();
  controls.update();
  cameraPlaced = true;
}
for (const b of document.querySelectorAll('[data-cam]')) {
  b.onclick = () => {
    state.camera = b.dataset.cam;
    document.querySelectorAll('[data-cam]').forEach((x) => x.classList.toggle('on', x === b));
    placeCamera();
  };
}
for (const b of document.querySelectorAll('[data-frame]')) {
  b.onclick = () => {
    state.frame = b.dataset.frame;
    state.worldOrigin = null;
    document.querySelectorAll('[data-frame]').forEach((x) => x.classList.toggle('on', x === b));
    placeCamera();
  };
}

// Drogue frame: everything relative to the drogue frame's origin (it moves with the
// tanker). World frame: relative to where that origin was when the world view began, so
// the formation is seen moving; the camera follows it by the same offset.
function origin() {
  const f = state.last;
  const d = f && f.drogues[0];
  const now = d && ok(d.origin) ? toV(d.origin) : f && f.tanker && ok(f.tanker.p) ? toV(f.tanker.p) : new THREE.Vector3();
  if (state.frame === 'drogue') return now;
  if (!state.worldOrigin) state.worldOrigin = now.clone();
  return state.worldOrigin;
}

// ---- drawing a frame ------------------------------------------------------------------
function draw(f) {
  const o = origin();
  if (f.tanker && ok(f.tanker.p)) {
    tanker.visible = true;
    place(tanker, f.tanker.p, f.tanker.euler, o);
  }
  for (const dj of f.drogues) {
    const d = drogue(dj.id);
    const pts = [dj.mount, ...dj.hose].filter(ok).map((p) => toV(p).sub(o));
    d.hose.geometry.setFromPoints(pts);
    const m = new THREE.Matrix4();
    d.nodes.count = pts.length;
    pts.forEach((p, i) => d.nodes.setMatrixAt(i, m.makeTranslation(p.x, p.y, p.z)));
    d.nodes.instanceMatrix.needsUpdate = true;
    if (ok(dj.p)) {
      const p = toV(dj.p).sub(o);
      d.basket.position.copy(p);
      d.rc.position.copy(p);
    }
    if (dj.id === f.drogues[0].id) frameAxes.position.copy(ok(dj.origin) ? toV(dj.origin).sub(o) : new THREE.Vector3());
  }
  for (const rj of f.receivers) {
    const r = receiver(rj.id);
    const visible = ok(rj.p) && ok(rj.euler);
    r.body.visible = r.tip.visible = r.probeLine.visible = visible;
    if (!visible) continue;
    place(r.body, rj.p, rj.euler, o);
    if (ok(rj.probe)) {
      const tip = toV(rj.probe).sub(o);
      r.tip.position.copy(tip);
      r.probeLine.geometry.setFromPoints([toV(rj.p).sub(o), tip]);
    }
    const d = drogues.get(rj.drogue);
    if (d && rj.rc) d.rc.scale.setScalar(rj.rc / 0.2);
  }
  grid.position.x = Math.round(-o.x / 5) * 5 - (-o.x % 5);
  if (!cameraPlaced) placeCamera();
  else if (state.frame === 'world') {
    // Follow the formation: keep the camera's offset from the moving focus.
    const d = f.drogues[0];
    if (d && ok(d.p)) {
      const now = toV(d.p).sub(o);
      const shift = now.clone().sub(focus);
      camera.position.add(shift);
      controls.target.add(shift);
      focus = now;
    }
  }
}

function fmt(x, n = 3) { return typeof x === 'number' ? x.toFixed(n) : '-'; }
function panel(f) {
  const st = document.getElementById('status');
  st.textContent = `${f.source === 'live' ? 'live' : 'recording ' + (f.playback ? f.playback.file : '')}  t = ${fmt(f.t, 2)} s  step ${f.step}`;
  const box = document.getElementById('receivers');
  const lines = f.receivers.map((r) => {
    const last = r.last ? `last: #${r.last.attempt} dR = ${fmt(r.last.dR)} m ${r.last.success ? 'OK' : r.last.aborted ? 'ABORTED' : 'miss'}` : 'last: -';
    return `receiver ${r.id}: attempt ${r.attempt ?? '-'}  phase ${r.phase ?? '-'}${r.lost ? '  LOST' : ''}\n  ${last}`;
  });
  const html = lines.map((l, i) => {
    const id = f.receivers[i].id;
    const mark = f.receivers.length > 1 && id === chartReceiver(f) ? ' (chart)' : '';
    return `<div class="rcv" data-rcv="${id}" style="cursor:pointer;color:#${receiver(id).color.toString(16).padStart(6, '0')}">${l}${mark}</div>`;
  }).join('');
  if (box.innerHTML !== html) box.innerHTML = html;
  state.attemptText = lines.join('\n');
}

// Strip chart: y and z of one receiver's probe-drogue error over the last 20 s (the
// first one, or the one clicked in the panel).
const chart = document.getElementById('chart');
const cx = chart.getContext('2d');
document.getElementById('receivers').addEventListener('click', (e) => {
  const el = e.target.closest('[data-rcv]');
  if (el) state.chartFor = Number(el.dataset.rcv);
});
function chartReceiver(f) {
  const r = f.receivers.find((x) => x.id === state.chartFor && x.err_d) || f.receivers.find((x) => x.err_d);
  return r ? r.id : null;
}
function strip(f) {
  const id = chartReceiver(f);
  const r = f.receivers.find((x) => x.id === id);
  if (!r) return;
  if (state.historyFor !== r.id || (state.history.length && f.t < state.history[state.history.length - 1].t)) {
    state.history = [];
    state.historyFor = r.id;
  }
  state.history.push({ t: f.t, y: r.err_d[1], z: r.err_d[2], rc: r.rc || 0.2 });
  while (state.history.length && state.history[0].t < f.t - 20) state.history.shift();
  const W = chart.width, H = chart.height, h = state.history;
  const rc = h[h.length - 1].rc;
  const span = Math.max(2 * rc, ...h.map((p) => Math.max(Math.abs(p.y), Math.abs(p.z)))) * 1.15;
  const X = (t) => ((t - (f.t - 20)) / 20) * W, Y = (v) => H / 2 - (v / span) * (H / 2);
  cx.clearRect(0, 0, W, H);
  cx.fillStyle = '#0b1016'; cx.fillRect(0, 0, W, H);
  cx.strokeStyle = '#20c060'; cx.setLineDash([4, 3]);
  for (const v of [rc, -rc]) { cx.beginPath(); cx.moveTo(0, Y(v)); cx.lineTo(W, Y(v)); cx.stroke(); }
  cx.setLineDash([]); cx.strokeStyle = '#445'; cx.beginPath(); cx.moveTo(0, Y(0)); cx.lineTo(W, Y(0)); cx.stroke();
  for (const [k, c] of [['y', '#f0a040'], ['z', '#60b0ff']]) {
    cx.strokeStyle = c; cx.beginPath();
    h.forEach((p, i) => (i ? cx.lineTo(X(p.t), Y(p[k])) : cx.moveTo(X(p.t), Y(p[k]))));
    cx.stroke();
  }
  cx.fillStyle = '#ccd'; cx.font = '11px monospace';
  cx.fillText(`receiver ${r.id}  y ${fmt(r.err_d[1])}  z ${fmt(r.err_d[2])} m  R_C ${fmt(rc, 2)} m  (\u00b1${fmt(span, 2)} m)`, 6, 12);
  cx.fillStyle = '#f0a040'; cx.fillText('y', W - 30, 12); cx.fillStyle = '#60b0ff'; cx.fillText('z', W - 15, 12);
}

// Recording controls.
let socket = null;
const send = (o) => socket && socket.readyState === 1 && socket.send(JSON.stringify(o));
document.getElementById('play').onclick = () => send({ cmd: 'play' });
document.getElementById('pause').onclick = () => send({ cmd: 'pause' });
document.getElementById('step').onclick = () => send({ cmd: 'step' });
document.getElementById('speed').onchange = (e) => send({ cmd: 'speed', value: Number(e.target.value) });
const slider = document.getElementById('slider');
slider.oninput = () => {
  const p = state.last && state.last.playback;
  if (p) send({ cmd: 'seek', t: p.t0 + (p.t1 - p.t0) * (slider.value / 1000) });
};
function playback(f) {
  const p = f.playback;
  document.getElementById('playback').style.display = p ? 'block' : 'none';
  if (!p) return;
  document.getElementById('clock').textContent = ` ${fmt(p.head, 2)} / ${fmt(p.t1, 2)} s ${p.playing ? 'playing' : 'paused'} x${p.speed}`;
  if (document.activeElement !== slider) slider.value = String(Math.round(((p.head - p.t0) / Math.max(p.t1 - p.t0, 1e-9)) * 1000));
}

function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.onopen = () => { state.connected = true; };
  socket.onclose = () => {
    state.connected = false;
    document.getElementById('status').textContent = 'disconnected (the viewer stopped?); retrying...';
    setTimeout(connect, 1000);
  };
  socket.onmessage = (ev) => {
    const f = JSON.parse(ev.data);
    state.last = f;
    state.frames += 1;
    draw(f);
    panel(f);
    strip(f);
    playback(f);
  };
}
connect();

function resize() {
  const w = window.innerWidth, h = window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();
renderer.setAnimationLoop(() => {
  controls.update();
  renderer.render(scene, camera);
});

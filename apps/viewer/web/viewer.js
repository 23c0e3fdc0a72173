// sightline's 3D viewer: shows the data sightline wrote into this page (no network, no server).
// Every pose comes from sightline's own forward kinematics; this script only sets transforms.
const data = JSON.parse(document.getElementById('sightline-data').textContent);
const threeSource = document.getElementById('three-module').textContent;
const THREE = await import(URL.createObjectURL(new Blob([threeSource], {type: 'text/javascript'})));

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);  // sightline's world is z-up
const OVERLAY = 1;  // layer of what the main view shows and the camera inset does not

const SIGHT = [  // per frame: seen, occluded, out of view, both
  {colour: 0x00b000, text: 'target seen'},
  {colour: 0xe00000, text: 'target occluded'},
  {colour: 0xff9900, text: 'target out of view'},
  {colour: 0x900000, text: 'target occluded and out of view'},
];

const view = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const background = new THREE.Color(0xeef1f4), sky = new THREE.Color(0xc4d8ec);
scene.background = background;
scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 5);
scene.add(sun);
const fill = new THREE.DirectionalLight(0xffffff, 0.8);  // from below: undersides are not black
fill.position.set(-2, 3, -4);
scene.add(fill);

function overlay(object) {
  object.traverse((o) => o.layers.set(OVERLAY));
  return object;
}

function geometryOf(mesh) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(mesh.vertices), 3));
  g.setIndex(new THREE.BufferAttribute(new Uint32Array(mesh.triangles), 1));
  g.computeVertexNormals();
  return g;
}

function surface(mesh, colour, extra = {}) {
  const material = new THREE.MeshPhongMaterial({
    color: colour, flatShading: true, side: THREE.DoubleSide, ...extra});
  return new THREE.Mesh(geometryOf(mesh), material);
}

// Switchable layers: name -> {objects, shown}.
const layers = new Map();
const toggles = document.getElementById('toggles');
function addLayer(name, label, colour, objects, shown = true) {
  layers.set(name, {objects, shown});
  for (const o of objects) o.visible = shown;
  const row = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = shown;
  box.dataset.layer = name;
  box.addEventListener('change', () => setLayer(name, box.checked));
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  swatch.style.background = '#' + new THREE.Color(colour).getHexString();
  row.append(box, swatch, label);
  toggles.appendChild(row);
}
function setLayer(name, shown) {
  const layer = layers.get(name);
  if (!layer) throw new Error('no layer ' + name);
  layer.shown = shown;
  for (const o of layer.objects) o.visible = shown;
  const box = toggles.querySelector(`input[data-layer="${name}"]`);
  if (box) box.checked = shown;
  render();
}

// Scene meshes: occluders hide the target, obstacles are collision only.
const occluders = [], obstacles = [];
for (const m of data.meshes) {
  if (m.kind === 'occluder') {
    const o = surface(m, 0xd74b37);
    o.name = m.name;
    occluders.push(o);
  } else {
    const o = surface(m, 0x7d91aa, {transparent: true, opacity: 0.55, depthWrite: false});
    o.name = m.name;
    obstacles.push(o);
  }
}
for (const o of [...occluders, ...obstacles]) scene.add(o);
if (occluders.length) addLayer('occluders', `occluders (${occluders.length})`, 0xd74b37, occluders);
if (obstacles.length) addLayer('obstacles', `obstacles (${obstacles.length})`, 0x7d91aa, obstacles);

// The occlusion boundary: front faces, separating faces, caps.
if (data.boundary) {
  const kinds = [
    ['front', 'front faces', 0xffc400, {transparent: true, opacity: 0.55, polygonOffset: true,
      polygonOffsetFactor: -1, polygonOffsetUnits: -1}, true],
    ['separating', 'separating faces', 0x7a4cff, {transparent: true, opacity: 0.08,
      depthWrite: false}, true],
    ['cap', 'caps', 0x909090, {transparent: true, opacity: 0.12, depthWrite: false}, false],
  ];
  for (const [key, label, colour, extra, shown] of kinds) {
    const part = data.boundary[key];
    if (!part || part.triangles.length === 0) continue;
    const o = overlay(surface(part, colour, extra));
    scene.add(o);
    addLayer(key, `${label} (${part.triangles.length / 3} triangles)`, colour, [o], shown);
  }
}

// The target.
const target = new THREE.Vector3(...data.target);
const targetBall = new THREE.Mesh(new THREE.SphereGeometry(0.02, 16, 12),
  new THREE.MeshPhongMaterial({color: 0x000000}));
targetBall.position.copy(target);
scene.add(targetBall);

// The roadmap's sensor positions.
if (data.roadmap.length) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(data.roadmap), 3));
  const points = overlay(new THREE.Points(g, new THREE.PointsMaterial(
    {color: 0x3060c0, size: 3, sizeAttenuation: false})));
  scene.add(points);
  addLayer('roadmap', `roadmap (${data.roadmap.length / 3} sensor positions)`, 0x3060c0,
    [points], data.roadmap.length / 3 <= 20000);
}

// The robot: one mesh per link (its collision geometry, in the link frame), posed per frame.
const robotMaterial = new THREE.MeshPhongMaterial({color: 0xb4b8c0, flatShading: true});
const links = data.robot.links.map((l) => {
  const o = new THREE.Mesh(geometryOf(l), robotMaterial);
  o.name = l.name;
  o.matrixAutoUpdate = false;
  scene.add(overlay(o));
  return o;
});
addLayer('robot', `robot ${data.robot.name} (${links.length} links)`, 0xb4b8c0, links);

// The camera frustum, in the camera frame (looking along +z), scaled per frame.
const cam = data.camera;
const tx = Math.tan(cam.horizontal_fov / 2), ty = Math.tan(cam.vertical_fov / 2);
const corners = [[-tx, -ty], [tx, -ty], [tx, ty], [-tx, ty]];
const frustumPoints = [];
for (let i = 0; i < 4; ++i) {
  const [x, y] = corners[i], [nx, ny] = corners[(i + 1) % 4];
  frustumPoints.push(0, 0, 0, x, y, 1, x, y, 1, nx, ny, 1);
}
const frustumGeometry = new THREE.BufferGeometry();
frustumGeometry.setAttribute('position', new THREE.Float32BufferAttribute(frustumPoints, 3));
const frustum = overlay(new THREE.LineSegments(frustumGeometry,
  new THREE.LineBasicMaterial({color: 0x202020})));
frustum.matrixAutoUpdate = false;
scene.add(frustum);
addLayer('frustum', 'camera frustum', 0x202020, [frustum]);

// The line of sight, coloured by visibility.
const sightGeometry = new THREE.BufferGeometry();
sightGeometry.setAttribute('position', new THREE.Float32BufferAttribute([0, 0, 0, 0, 0, 0], 3));
const sightLine = overlay(new THREE.Line(sightGeometry, new THREE.LineBasicMaterial({color: 0x00b000})));
scene.add(sightLine);
addLayer('sight', 'line of sight', 0x00b000, [sightLine]);

// Each path's sensor trail, coloured by visibility.
const paths = data.paths.length ? data.paths : [{name: 'no path', times: [0], ...data.home}];
const trails = paths.map((p) => {
  const positions = [], colours = [];
  for (let f = 0; f < p.sight.length; ++f) {
    positions.push(p.sensor_poses[7 * f], p.sensor_poses[7 * f + 1], p.sensor_poses[7 * f + 2]);
    const c = new THREE.Color(SIGHT[p.sight[f]].colour);
    colours.push(c.r, c.g, c.b);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(colours, 3));
  const line = overlay(new THREE.Line(g, new THREE.LineBasicMaterial({vertexColors: true})));
  scene.add(line);
  return line;
});
if (data.paths.length) addLayer('trail', 'sensor path', 0x00b000, trails);

// The camera inset: what the sensor sees (the scene and the target; no overlays, no robot).
const sensorCamera = new THREE.PerspectiveCamera(
  THREE.MathUtils.radToDeg(cam.vertical_fov), tx / ty, Math.max(cam.near || 0, 0.01),
  cam.far || 50);
sensorCamera.matrixAutoUpdate = false;
const opticalToThree = new THREE.Matrix4().makeRotationX(Math.PI);  // +z ahead, y down -> -z, y up

// Main camera, framed on the occluders, the robot, the roadmap and the target (not on the
// boundary, whose separating faces reach far out, nor on obstacles such as floors).
const mainCamera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
mainCamera.layers.enable(OVERLAY);
const box = new THREE.Box3().expandByPoint(target);
for (const o of occluders) box.expandByObject(o);

// Per frame: the current path and frame.
let pathIndex = 0, frameIndex = 0;
const slider = document.getElementById('slider');
const timeText = document.getElementById('time');
const statusText = document.getElementById('status');
const insetFrame = document.getElementById('inset-frame');
const pose = new THREE.Matrix4(), position = new THREE.Vector3(), rotation = new THREE.Quaternion();
const one = new THREE.Vector3(1, 1, 1);
function poseAt(values, i, scale = one) {
  position.fromArray(values, 7 * i);
  rotation.fromArray(values, 7 * i + 3);
  return pose.compose(position, rotation, scale);
}

function setFrame(i) {
  const p = paths[pathIndex];
  frameIndex = Math.max(0, Math.min(p.sight.length - 1, Math.round(i)));
  slider.value = String(frameIndex);
  for (let l = 0; l < links.length; ++l) {
    links[l].matrix.copy(poseAt(p.link_poses, frameIndex * links.length + l));
    links[l].matrixWorldNeedsUpdate = true;
  }
  const X_WS = poseAt(p.sensor_poses, frameIndex).clone();
  const eye = new THREE.Vector3().setFromMatrixPosition(X_WS);
  const reach = Math.min(cam.far || Infinity, Math.max(0.25, eye.distanceTo(target)));
  frustum.matrix.copy(poseAt(p.sensor_poses, frameIndex, new THREE.Vector3(reach, reach, reach)));
  frustum.matrixWorldNeedsUpdate = true;
  sightGeometry.attributes.position.setXYZ(0, eye.x, eye.y, eye.z);
  sightGeometry.attributes.position.setXYZ(1, target.x, target.y, target.z);
  sightGeometry.attributes.position.needsUpdate = true;
  sightGeometry.computeBoundingSphere();
  const s = SIGHT[p.sight[frameIndex]];
  sightLine.material.color.setHex(s.colour);
  sensorCamera.matrix.multiplyMatrices(X_WS, opticalToThree);
  sensorCamera.matrixWorldNeedsUpdate = true;
  const t = p.times[frameIndex], end = p.times[p.times.length - 1];
  timeText.textContent = `${t.toFixed(2)} s / ${end.toFixed(2)} s`;
  statusText.textContent = s.text;
  statusText.style.color = '#' + new THREE.Color(s.colour).getHexString();
  insetFrame.style.borderColor = statusText.style.color;
  render();
}

function setPath(i) {
  pathIndex = Math.max(0, Math.min(paths.length - 1, i));
  trails.forEach((t, k) => { t.visible = layers.get('trail')?.shown !== false && k === pathIndex; });
  slider.max = String(paths[pathIndex].sight.length - 1);
  document.getElementById('path').value = String(pathIndex);
  setFrame(0);
}

// Orbit controls: turn about a centre point, move it, zoom.
const orbit = {centre: new THREE.Vector3(), distance: 3, azimuth: -2.2, elevation: 0.45};
function placeCamera() {
  const c = Math.cos(orbit.elevation);
  mainCamera.position.set(
    orbit.centre.x + orbit.distance * c * Math.cos(orbit.azimuth),
    orbit.centre.y + orbit.distance * c * Math.sin(orbit.azimuth),
    orbit.centre.z + orbit.distance * Math.sin(orbit.elevation));
  mainCamera.lookAt(orbit.centre);
}
let drag = null;
renderer.domElement.addEventListener('contextmenu', (e) => e.preventDefault());
renderer.domElement.addEventListener('pointerdown', (e) => {
  drag = {x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey};
  renderer.domElement.setPointerCapture(e.pointerId);
});
renderer.domElement.addEventListener('pointerup', () => { drag = null; });
renderer.domElement.addEventListener('pointermove', (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  if (drag.pan) {
    const scale = orbit.distance / renderer.domElement.clientHeight;
    const right = new THREE.Vector3().setFromMatrixColumn(mainCamera.matrixWorld, 0);
    const up = new THREE.Vector3().setFromMatrixColumn(mainCamera.matrixWorld, 1);
    orbit.centre.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
  } else {
    orbit.azimuth -= dx * 0.008;
    orbit.elevation = Math.max(-1.5, Math.min(1.5, orbit.elevation + dy * 0.008));
  }
  placeCamera();
  render();
});
renderer.domElement.addEventListener('wheel', (e) => {
  e.preventDefault();
  orbit.distance *= Math.exp(e.deltaY * 0.001);
  placeCamera();
  render();
}, {passive: false});

// The inset's size and place: bottom right, above the player.
function insetRect() {
  const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
  const width = Math.round(Math.min(w * 0.3, 360));
  const height = Math.round(width * ty / tx);
  return {x: w - width - 8, y: 56, width, height, canvasHeight: h};
}

function render() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setScissorTest(false);
  renderer.setViewport(0, 0, w, h);
  scene.background = background;
  renderer.render(scene, mainCamera);
  const r = insetRect();
  renderer.setScissorTest(true);
  renderer.setScissor(r.x, r.y, r.width, r.height);
  renderer.setViewport(r.x, r.y, r.width, r.height);
  scene.background = sky;
  renderer.render(scene, sensorCamera);
  renderer.setScissorTest(false);
  Object.assign(insetFrame.style, {left: `${r.x}px`, top: `${r.canvasHeight - r.y - r.height}px`,
    width: `${r.width}px`, height: `${r.height}px`});
}

function resize() {
  renderer.setSize(view.clientWidth, view.clientHeight);
  mainCamera.aspect = view.clientWidth / Math.max(1, view.clientHeight);
  mainCamera.updateProjectionMatrix();
  render();
}

// Playback in real time along the path's own clock, looping.
let playing = false, clockStart = 0, timeStart = 0;
const playButton = document.getElementById('play');
// The next frame: on the browser's animation frame, or after 50 ms where there is none (a
// hidden or headless tab may not run animation frames).
function nextFrame(step) {
  let done = false;
  const once = () => { if (!done) { done = true; step(performance.now()); } };
  requestAnimationFrame(once);
  setTimeout(once, 50);
}
function tick(now) {
  if (!playing) return;
  const p = paths[pathIndex];
  const end = p.times[p.times.length - 1];
  let t = timeStart + (now - clockStart) / 1000;
  if (t > end) {
    t = p.times[0];
    timeStart = t;
    clockStart = now;
  }
  let f = frameIndex;
  while (f + 1 < p.times.length && p.times[f + 1] <= t) ++f;
  if (f < frameIndex) f = 0;
  setFrame(f);
  nextFrame(tick);
}
function play(on) {
  playing = on && paths[pathIndex].sight.length > 1;
  playButton.innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
  if (playing) {
    if (frameIndex >= paths[pathIndex].sight.length - 1) setFrame(0);
    timeStart = paths[pathIndex].times[frameIndex];
    clockStart = performance.now();
    nextFrame(tick);
  }
}
playButton.addEventListener('click', () => play(!playing));
slider.addEventListener('input', () => { play(false); setFrame(Number(slider.value)); });

const pathSelect = document.getElementById('path');
paths.forEach((p, i) => {
  const option = document.createElement('option');
  option.value = String(i);
  option.textContent = p.name;
  pathSelect.appendChild(option);
});
pathSelect.addEventListener('change', () => { play(false); setPath(Number(pathSelect.value)); });
document.getElementById('title').textContent = data.title;

// Frame the view on the scene with the robot at its first pose.
setPath(0);
for (const l of links) { l.updateMatrixWorld(true); box.expandByObject(l); }
if (data.roadmap.length) box.expandByObject(scene.children.find((o) => o.isPoints));
box.getCenter(orbit.centre);
orbit.distance = Math.max(0.5, box.getSize(new THREE.Vector3()).length() * 1.15);
placeCamera();
window.addEventListener('resize', resize);
resize();

// For scripts and tests: the viewer's state and controls.
window.sightlineViewer = {
  data, THREE, renderer, scene, camera: mainCamera,
  get frame() { return frameIndex; },
  get path() { return pathIndex; },
  frameCount: () => paths[pathIndex].sight.length,
  setFrame, setPath, setLayer, play, render,
  /** The robot's bounding box on the canvas, in CSS pixels from the top left. */
  robotScreenBox() {
    scene.updateMatrixWorld(true);
    const b = new THREE.Box3();
    for (const l of links) b.expandByObject(l);
    const w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
    const r = {left: Infinity, top: Infinity, right: -Infinity, bottom: -Infinity};
    for (let k = 0; k < 8; ++k) {
      const v = new THREE.Vector3(k & 1 ? b.max.x : b.min.x, k & 2 ? b.max.y : b.min.y,
        k & 4 ? b.max.z : b.min.z).project(mainCamera);
      const x = (v.x + 1) / 2 * w, y = (1 - v.y) / 2 * h;
      r.left = Math.min(r.left, x); r.right = Math.max(r.right, x);
      r.top = Math.min(r.top, y); r.bottom = Math.max(r.bottom, y);
    }
    return r;
  },
  insetRect,
  ready: true,
};
document.body.dataset.ready = 'true';

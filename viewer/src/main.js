// The viewer of reodesic's HTML reports (src/viz/html_report.cpp writes the page). The page embeds
// this bundle and one JSON block, <script id="reodesic-data" type="application/json">, with both
// meshes as base64 typed arrays; it fetches nothing. Both shapes are drawn side by side, each in its
// own viewport but through ONE camera, so orbiting, zooming or panning either side moves both (each
// mesh is centred and scaled to unit radius first). Robust matches are spheres of the same colour on
// both sides, joined by lines drawn on a 2D overlay across the two viewports.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

function decode(b64, Type) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

// A perceptual blue-to-red ramp (a short "turbo"-like table), t in [0, 1].
const RAMP = [
  [0.19, 0.07, 0.23], [0.27, 0.42, 0.93], [0.11, 0.78, 0.87], [0.38, 0.99, 0.42],
  [0.86, 0.89, 0.21], [0.98, 0.53, 0.13], [0.80, 0.20, 0.03], [0.48, 0.02, 0.01],
];
function ramp(t, out, o) {
  const x = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1);
  const i = Math.min(Math.floor(x), RAMP.length - 2);
  const f = x - i;
  for (let c = 0; c < 3; ++c) out[o + c] = RAMP[i][c] * (1 - f) + RAMP[i + 1][c] * f;
}

function buildMesh(shape) {
  const positions = decode(shape.positions, Float32Array);
  const indices = decode(shape.indices, Uint32Array);
  const rgb = decode(shape.colors, Uint8Array);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setIndex(new THREE.BufferAttribute(indices, 1));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  const colors = new Float32Array(rgb.length);
  for (let i = 0; i < rgb.length; ++i) colors[i] = rgb[i] / 255;
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  const material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
  const mesh = new THREE.Mesh(geometry, material);
  // Centre and scale to unit radius so that one camera frames both shapes alike.
  const sphere = geometry.boundingSphere;
  const radius = sphere.radius > 0 ? sphere.radius : 1;
  const group = new THREE.Group();
  group.scale.setScalar(1 / radius);
  mesh.position.copy(sphere.center).multiplyScalar(-1);
  group.add(mesh);
  return { group, mesh, geometry, positions, transferColors: colors, radius };
}

function errorColors(error, errorMax) {
  const colors = new Float32Array(error.length * 3);
  for (let v = 0; v < error.length; ++v) {
    const e = error[v];
    if (Number.isNaN(e)) colors.set([0.55, 0.55, 0.55], 3 * v);      // no truth line here
    else if (!Number.isFinite(e)) colors.set([0.85, 0.0, 0.85], 3 * v);  // unmatched or unreachable
    else ramp(e / errorMax, colors, 3 * v);
  }
  return colors;
}

function makeScene(part) {
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.6));
  scene.add(part.group);
  return scene;
}

// One instanced sphere per robust match on a shape: a single draw call however many there are.
function makeSpheres(part, vertices, colors, size) {
  const geometry = new THREE.SphereGeometry(size, 12, 8);
  const material = new THREE.MeshLambertMaterial();
  const spheres = new THREE.InstancedMesh(geometry, material, Math.max(vertices.length, 1));
  spheres.count = vertices.length;
  const m = new THREE.Matrix4();
  const c = new THREE.Color();
  for (let k = 0; k < vertices.length; ++k) {
    const v = vertices[k];
    const p = part.positions;
    m.makeTranslation(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
    m.scale(new THREE.Vector3(part.radius, part.radius, part.radius));
    spheres.setMatrixAt(k, m);
    c.setRGB(colors[3 * k], colors[3 * k + 1], colors[3 * k + 2]);
    spheres.setColorAt(k, c);
  }
  part.mesh.add(spheres);
  return spheres;
}

function curveSvg(curve) {
  const W = 220, H = 130, L = 30, B = 24, T = 6, R = 14;
  const xs = curve.thresholds, ys = curve.fractions;
  const xmax = xs.length ? xs[xs.length - 1] || 1 : 1;
  const px = (x) => L + (x / xmax) * (W - L - R);
  const py = (y) => H - B - y * (H - B - T);
  const pts = xs.map((x, i) => `${px(x).toFixed(1)},${py(ys[i]).toFixed(1)}`).join(' ');
  let grid = '';
  for (let k = 0; k <= 4; ++k) {
    const y = py(k / 4);
    grid += `<line x1="${L}" x2="${W - R}" y1="${y}" y2="${y}" stroke="#ddd"/>`;
    grid += `<text x="${L - 4}" y="${y + 3}" text-anchor="end">${k * 25}%</text>`;
  }
  for (let k = 0; k <= 5; ++k) {
    const x = px((k / 5) * xmax);
    grid += `<text x="${x}" y="${H - B + 12}" text-anchor="middle">${((k / 5) * xmax).toFixed(2)}</text>`;
  }
  return `<svg width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-size="9" font-family="sans-serif">` +
    `${grid}<polyline fill="none" stroke="#c0392b" stroke-width="2" points="${pts}"/>` +
    `<text x="${(L + W - R) / 2}" y="${H - 2}" text-anchor="middle">geodesic error / sqrt(area)</text></svg>`;
}

function main() {
  const data = JSON.parse(document.getElementById('reodesic-data').textContent);
  const source = buildMesh(data.source);
  const target = buildMesh(data.target);
  const scenes = [makeScene(source), makeScene(target)];

  const error = data.target.error ? decode(data.target.error, Float32Array) : null;
  const errorMax = data.target.errorMax || 0.25;
  const heat = error ? errorColors(error, errorMax) : null;

  // Robust matches: (source, target) vertex pairs, coloured like the source vertex.
  const robust = data.robust ? decode(data.robust, Int32Array) : new Int32Array(0);
  const count = robust.length / 2;
  const rs = [], rt = [];
  const rc = new Float32Array(3 * count);
  for (let k = 0; k < count; ++k) {
    rs.push(robust[2 * k]);
    rt.push(robust[2 * k + 1]);
    rc.set(source.transferColors.subarray(3 * rs[k], 3 * rs[k] + 3), 3 * k);
  }
  const sphereSize = 0.018;
  const spheres = [makeSpheres(source, rs, rc, sphereSize), makeSpheres(target, rt, rc, sphereSize)];

  const canvas = document.getElementById('view');
  const overlay = document.getElementById('overlay');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setScissorTest(true);

  // Look along the shapes' thinnest axis with their longest one up (a standing body seen from the
  // front), judged on both bounding boxes together.
  const extent = [0, 0, 0];
  for (const part of [source, target]) {
    part.geometry.computeBoundingBox();
    const size = part.geometry.boundingBox.getSize(new THREE.Vector3());
    [size.x, size.y, size.z].forEach((s, a) => { extent[a] += s / part.radius; });
  }
  const axes = [0, 1, 2].sort((a, b) => extent[a] - extent[b]);
  const unit = (a) => new THREE.Vector3(a === 0 ? 1 : 0, a === 1 ? 1 : 0, a === 2 ? 1 : 0);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  const home = unit(axes[0]).multiplyScalar(3.6);
  camera.up.copy(unit(axes[2]));
  camera.position.copy(home);
  const controls = new OrbitControls(camera, overlay);
  controls.enableDamping = false;
  const light = new THREE.DirectionalLight(0xffffff, 1.4);
  camera.add(light);
  light.position.set(0.5, 1, 1);

  const state = { error: false, lines: true, spheres: true };
  const ctx = overlay.getContext('2d');
  const tmp = new THREE.Vector3();

  function resize() {
    const w = window.innerWidth, h = window.innerHeight;
    renderer.setSize(w, h, false);
    canvas.style.width = overlay.style.width = `${w}px`;
    canvas.style.height = overlay.style.height = `${h}px`;
    const dpr = window.devicePixelRatio || 1;
    overlay.width = Math.round(w * dpr);
    overlay.height = Math.round(h * dpr);
    camera.aspect = w / 2 / h;
    camera.updateProjectionMatrix();
  }

  // Screen position (CSS pixels) of vertex v of a part drawn in viewport `side` (0 left, 1 right).
  function project(part, v, side, w, h) {
    const p = part.positions;
    tmp.set(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
    part.mesh.localToWorld(tmp);
    tmp.project(camera);
    return [(side + (tmp.x + 1) / 2) * (w / 2), ((1 - tmp.y) / 2) * h, tmp.z];
  }

  function draw() {
    const w = window.innerWidth, h = window.innerHeight;
    scenes.forEach((scene, side) => {
      scene.add(camera);
      renderer.setViewport(side * (w / 2), 0, w / 2, h);
      renderer.setScissor(side * (w / 2), 0, w / 2, h);
      renderer.render(scene, camera);
    });
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    ctx.strokeStyle = '#999';
    ctx.beginPath();
    ctx.moveTo(w / 2, 0);
    ctx.lineTo(w / 2, h);
    ctx.stroke();
    if (state.lines && count > 0) {
      ctx.globalAlpha = 0.55;
      ctx.lineWidth = 1;
      for (let k = 0; k < count; ++k) {
        const a = project(source, rs[k], 0, w, h);
        const b = project(target, rt[k], 1, w, h);
        const c = rc.subarray(3 * k, 3 * k + 3);
        ctx.strokeStyle = `rgb(${(c[0] * 200) | 0},${(c[1] * 200) | 0},${(c[2] * 200) | 0})`;
        ctx.beginPath();
        ctx.moveTo(a[0], a[1]);
        ctx.lineTo(b[0], b[1]);
        ctx.stroke();
      }
      ctx.globalAlpha = 1;
    }
  }

  function setColours() {
    const attribute = target.geometry.getAttribute('color');
    attribute.array.set(state.error && heat ? heat : target.transferColors);
    attribute.needsUpdate = true;
    document.getElementById('legend').style.display = state.error ? 'block' : 'none';
    document.getElementById('target-label').textContent =
      state.error ? 'target: geodesic error per vertex (vs. truth)' : 'target: colours carried through the map';
  }

  const actions = {
    e: () => { if (heat) { state.error = !state.error; setColours(); } },
    l: () => { state.lines = !state.lines; },
    s: () => { state.spheres = !state.spheres; spheres.forEach((x) => { x.visible = state.spheres; }); },
    r: () => { camera.position.copy(home); controls.target.set(0, 0, 0); controls.update(); },
  };
  document.querySelectorAll('button[data-key]').forEach((b) => {
    if (b.dataset.key === 'e' && !heat) b.disabled = true;
    b.addEventListener('click', () => { actions[b.dataset.key](); draw(); });
  });
  window.addEventListener('keydown', (ev) => {
    if (actions[ev.key]) { actions[ev.key](); draw(); }
  });
  controls.addEventListener('change', draw);
  window.addEventListener('resize', () => { resize(); draw(); });

  if (data.curve && data.curve.thresholds.length) {
    const panel = document.getElementById('curve');
    panel.innerHTML = '<div>share of truth lines within each error</div>' + curveSvg(data.curve);
    panel.style.display = 'block';
  }
  if (heat) {
    document.getElementById('legend-max').textContent = errorMax.toFixed(2);
    const bar = document.getElementById('legend-bar');
    bar.style.background = `linear-gradient(to right, ${RAMP.map((c) =>
      `rgb(${(c[0] * 255) | 0},${(c[1] * 255) | 0},${(c[2] * 255) | 0})`).join(',')})`;
  }
  resize();
  controls.update();
  if (heat && window.location.hash === '#error') state.error = true;  // open on the heat map
  setColours();
  draw();  // drawn once at load (a headless screenshot needs no animation loop), then on every change
}

main();

// The visualisation system: the line in 3D (ballast, sleepers, rails with their cant,
// masts, trees, hills on the horizon) and the tilting car on its bogies. The camera is
// either the driver's eye, fixed to the car body (so the horizon rolls with the body's
// roll: cant plus suspension roll plus tilt, as the driver feels it), or outside, ahead
// of the car on the outer side of the curve. The train is moved every frame from the
// newest state extrapolated in simulation time; the network brings ~50 states a second.
//
// World axes: X east, Y up, Z south (plan y = north = -Z). Track frame objects use
// Euler order YXZ: yaw = heading, roll about the local forward axis (+X, package roll,
// left side up positive).
import * as THREE from './vendor/three.module.min.js';
import { LineGeometry, Link, SimClock, epochMs, logFrame, remember, shown, stats } from './common.js';
import { DomeOutput, alignmentGrid } from './dome.js';

const CHUNK = 100; // m of track per mesh chunk
const BEHIND = 200; // m of track kept behind the car
const AHEAD = 1200; // m of track built ahead
const SLEEPERS_AHEAD = 400; // m ahead with sleepers (further on they are below a pixel)
const SLEEPER = 0.6; // m between sleepers
const MAST = 60; // m between masts
const TRACK_PAST_BUFFER = 4; // m of rails drawn past the buffer stop
const BUFFER_GAP = 1.5; // m from the front of a train standing at the end to the buffer stop
const TREES = 14; // per chunk, on both sides
const EYE = 2.7; // m, driver's eye above rail
const EXTRAPOLATE = 1.0; // s: the longest the train is moved on past its newest sample
const SKY = new THREE.Color(0x9cc2e6);
const HORIZON = new THREE.Color(0xc9dcea);
const GRASS = 0x587a3c;
// Adaptive render resolution: the pixel ratio (per CSS pixel) follows the frame interval
// so that a slow or software GPU still draws some 40 frames a second (the display delay is
// about two frame intervals); a fast one stays at 1.
const FRAME_SLOW = 26; // ms: over this (median of a window), lower the resolution
const FRAME_FAST = 18; // ms: under this, raise it
const SCALE_MIN = 0.4;
const SCALE_WINDOW = 1000; // ms of frames per decision
const LOOK_FORWARD = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), -Math.PI / 2); // camera −z onto +x

function random(seed) { // small deterministic generator per chunk
  let t = seed >>> 0;
  return () => {
    t += 0x6D2B79F5;
    let r = Math.imul(t ^ (t >>> 15), 1 | t);
    r ^= r + Math.imul(r ^ (r >>> 7), 61 | r);
    return ((r ^ (r >>> 14)) >>> 0) / 4294967296;
  };
}

// Frame of the track at s: position, forward, left and up of the canted track plane.
function trackFrame(line, s) {
  const p = line.at(s);
  const c = Math.cos(p.heading), sn = Math.sin(p.heading);
  const f = new THREE.Vector3(c, 0, -sn);
  const left = new THREE.Vector3(-sn, 0, -c);
  const r = -p.cant; // the track plane rolls by -cant (left side up positive)
  const l2 = left.clone().multiplyScalar(Math.cos(r)).add(new THREE.Vector3(0, Math.sin(r), 0));
  const u2 = new THREE.Vector3(0, Math.cos(r), 0).addScaledVector(left, -Math.sin(r));
  return { p, o: new THREE.Vector3(p.x, p.elevation, -p.y), f, l: l2, u: u2 };
}

const SUN = new THREE.Vector3(0.4, 1, 0.3).normalize();

// One chunk's static geometry gathered into a single mesh with baked shading (vertex
// colours, no lights): one draw call per chunk, cheap even for a software renderer.
class Mesher {
  constructor() {
    this.pos = [];
    this.col = [];
    this.index = [];
  }

  // A strip along the track through cross-section points (lateral d, height h), one
  // face per pair of consecutive points, each face with its own colour, varied per
  // vertex by ± jitter/2 (a texture at the cost of vertex colours) with `rnd`.
  strip(line, s0, s1, profile, colours, jitter = 0, rnd = Math.random) {
    const stations = [];
    for (let s = s0; s <= s1 + 1e-6; s += line.spacing) stations.push(trackFrame(line, s));
    for (let k = 0; k < profile.length - 1; k++) {
      const colour = new THREE.Color(colours[k]);
      const first = this.pos.length / 3;
      for (const fr of stations) {
        for (const [d, h] of [profile[k], profile[k + 1]]) {
          const v = fr.o.clone().addScaledVector(fr.l, d).addScaledVector(fr.u, h);
          const shade = 1 + jitter * (rnd() - 0.5);
          this.pos.push(v.x, v.y, v.z);
          this.col.push(colour.r * shade, colour.g * shade, colour.b * shade);
        }
      }
      for (let j = 0; j < stations.length - 1; j++) {
        const a = first + 2 * j;
        this.index.push(a, a + 2, a + 1, a + 1, a + 2, a + 3);
      }
    }
  }

  // The triangles of `geometry` placed by `matrix`, in `colour` shaded by the sun.
  shape(geometry, matrix, colour) {
    const p = geometry.getAttribute('position'), n = geometry.getAttribute('normal');
    const normalMatrix = new THREE.Matrix3().getNormalMatrix(matrix);
    const first = this.pos.length / 3;
    const v = new THREE.Vector3(), w = new THREE.Vector3(), c = new THREE.Color(colour);
    for (let i = 0; i < p.count; i++) {
      v.fromBufferAttribute(p, i).applyMatrix4(matrix);
      w.fromBufferAttribute(n, i).applyMatrix3(normalMatrix).normalize();
      const shade = 0.55 + 0.45 * Math.max(w.dot(SUN), 0);
      this.pos.push(v.x, v.y, v.z);
      this.col.push(c.r * shade, c.g * shade, c.b * shade);
    }
    const index = geometry.getIndex();
    for (let i = 0; i < index.count; i++) this.index.push(first + index.getX(i));
  }

  mesh(material) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(this.pos, 3));
    g.setAttribute('color', new THREE.Float32BufferAttribute(this.col, 3));
    g.setIndex(this.index);
    g.computeBoundingSphere();
    return new THREE.Mesh(g, material);
  }
}

function frameMatrix(fr, along, lateral, height, m) {
  const pos = fr.o.clone().addScaledVector(fr.f, along).addScaledVector(fr.l, lateral).addScaledVector(fr.u, height);
  return m.makeBasis(fr.f, fr.u, fr.l.clone().negate()).setPosition(pos);
}

class Track {
  constructor(scene, line, gauge) {
    this.scene = scene;
    this.line = line;
    this.half = gauge / 2;
    this.end = line.length; // (moved to just past the buffer stop once it is placed)
    this.chunks = new Map();
    this.sleepers = new Map();
    this.materials = {
      chunk: new THREE.MeshBasicMaterial({ vertexColors: true }),
    };
    this.geometries = {
      sleeper: new THREE.BoxGeometry(0.26, 0.12, 2.6),
      mast: new THREE.BoxGeometry(0.3, 7.5, 0.3),
      arm: new THREE.BoxGeometry(0.12, 0.12, 4.2),
      tree: new THREE.ConeGeometry(2.2, 9, 7),
    };
  }

  update(s) {
    const first = Math.max(Math.floor((s - BEHIND) / CHUNK), 0);
    const end = Math.floor(this.end / CHUNK);
    this.window(this.chunks, first, Math.min(Math.floor((s + AHEAD) / CHUNK), end), (k) => this.build(k));
    this.window(this.sleepers, first, Math.min(Math.floor((s + SLEEPERS_AHEAD) / CHUNK), end),
      (k) => this.buildSleepers(k));
  }

  // Keep the chunks first…last of `map`, building the missing ones, dropping the others.
  window(map, first, last, build) {
    for (const [k, object] of map) {
      if (k < first || k > last) {
        this.scene.remove(object);
        object.traverse((o) => { if (o.geometry && !Object.values(this.geometries).includes(o.geometry)) o.geometry.dispose(); });
        if (object.dispose) object.dispose();
        map.delete(k);
      }
    }
    for (let k = first; k <= last; k++) if (!map.has(k)) map.set(k, build(k));
  }

  buildSleepers(k) {
    const s0 = k * CHUNK, s1 = Math.min(s0 + CHUNK, this.end);
    const m = new THREE.Matrix4();
    const mesher = new Mesher();
    for (let s = s0 + SLEEPER / 2; s < s1; s += SLEEPER) {
      mesher.shape(this.geometries.sleeper, frameMatrix(trackFrame(this.line, s), 0, 0, -0.06, m), 0xb8b2a8);
    }
    const mesh = mesher.mesh(this.materials.chunk);
    this.scene.add(mesh);
    return mesh;
  }

  build(k) {
    const line = this.line, h = this.half;
    const s0 = k * CHUNK, s1 = Math.min(s0 + CHUNK, this.end);
    const mesher = new Mesher();
    const rnd = random(k * 2654435761);
    mesher.strip(line, s0, s1, [[-3.4, -0.75], [-1.9, -0.08], [1.9, -0.08], [3.4, -0.75]], [0x625c54, 0x746d63, 0x625c54], 0.25, rnd);
    for (const side of [-1, 1]) { // verges, mottled: the ground rushing past
      mesher.strip(line, s0, s1, side < 0 ? [[-24, -0.78], [-3.4, -0.75]] : [[3.4, -0.75], [24, -0.78]], [GRASS], 0.5, rnd);
    }
    const rail = (d) => [[d - 0.036, 0.0], [d - 0.036, 0.17], [d + 0.036, 0.17], [d + 0.036, 0.0]];
    for (const d of [h, -h]) mesher.strip(line, s0, s1, rail(d), [0x4b3a2e, 0xdfe3e6, 0x4b3a2e]);
    const m = new THREE.Matrix4();
    for (let s = Math.ceil(s0 / MAST) * MAST; s < s1; s += MAST) {
      const fr = trackFrame(line, s);
      mesher.shape(this.geometries.mast, frameMatrix(fr, 0, 3.4, 3.75, m), 0x9aa0a6);
      mesher.shape(this.geometries.arm, frameMatrix(fr, 0, 1.5, 6.6, m), 0x9aa0a6);
    }
    for (let i = 0; i < TREES; i++) {
      const fr = trackFrame(line, s0 + rnd() * (s1 - s0));
      const side = rnd() < 0.5 ? -1 : 1;
      const pos = fr.o.clone().addScaledVector(fr.l, side * (14 + rnd() * 120)).add(new THREE.Vector3(0, 3.6, 0));
      mesher.shape(this.geometries.tree, m.makeScale(1, 0.7 + rnd() * 0.8, 1).setPosition(pos), 0x2f5a2a);
    }
    const mesh = mesher.mesh(this.materials.chunk);
    this.scene.add(mesh);
    return mesh;
  }
}

// A buffer stop across the track at `s`: two posts, a red and white beam, buffers.
function bufferStop(world, line, s, gauge) {
  const group = new THREE.Group();
  const fr = trackFrame(line, s);
  const m = new THREE.Matrix4();
  const add = (mesh, along, lateral, height) => {
    mesh.applyMatrix4(frameMatrix(fr, along, lateral, height, m));
    group.add(mesh);
  };
  for (const side of [-1, 1]) {
    add(box(0.3, 1.3, 0.3, 0x3a3a3a), 0, side * gauge / 2, 0.65);
    add(box(0.5, 0.35, 0.35, 0x222222), -0.35, side * 0.95, 1.05); // buffers, at the car's
  }
  for (let i = 0; i < 6; i++) {
    add(box(0.4, 0.5, 0.5, i % 2 ? 0xffffff : 0xc62828), 0.1, (i - 2.5) * 0.5, 1.05);
  }
  add(box(0.1, 0.6, 0.6, 0xc62828), 0.2, 0, 1.9); // the stop board
  world.add(group);
  return group;
}

function box(w, h, d, colour) {
  return new THREE.Mesh(new THREE.BoxGeometry(w, h, d), new THREE.MeshLambertMaterial({ color: colour }));
}

// The car: body on its roll pivot (centre of gravity height), two bogies with wheels.
class Car {
  constructor(scene, vehicle) {
    this.v = vehicle;
    const L = vehicle.length;
    this.body = new THREE.Group();
    this.pivot = vehicle.body_cg_height;
    const shell = box(L, 3.0, 2.9, 0xf2f2f0);
    shell.position.y = 2.55 - this.pivot;
    const band = box(L - 1.5, 0.75, 2.92, 0x1f3b73);
    band.position.y = 2.75 - this.pivot;
    const skirt = box(L, 0.3, 2.92, 0xb0262b);
    skirt.position.y = 1.3 - this.pivot;
    const roof = box(L - 0.4, 0.25, 2.5, 0xc8ccd0);
    roof.position.y = 4.15 - this.pivot;
    this.body.add(shell, band, skirt, roof);
    this.bogies = [0, 1].map(() => {
      const g = new THREE.Group();
      const frame = box(3.4, 0.45, 2.2, 0x30343a);
      frame.position.y = vehicle.bogie_cg_height + 0.05;
      g.add(frame);
      const wheel = new THREE.CylinderGeometry(0.43, 0.43, 0.14, 18);
      const steel = new THREE.MeshLambertMaterial({ color: 0x55595e });
      for (const x of [-vehicle.wheelbase_half, vehicle.wheelbase_half]) {
        for (const z of [-0.75, 0.75]) {
          const w = new THREE.Mesh(wheel, steel);
          w.rotation.x = Math.PI / 2;
          w.position.set(x, 0.43, z);
          g.add(w);
        }
      }
      g.rotation.order = 'YXZ';
      scene.add(g);
      return g;
    });
    this.body.rotation.order = 'YXZ';
    scene.add(this.body);
  }

  // Place the car with its centre at s (m): bogies on the track at s ± a, the body on
  // the chord between them, rolled by the cant plus its roll relative to the track.
  place(line, s, state) {
    const a = this.v.bogie_half_spacing;
    const ends = [s + a, s - a].map((x) => trackFrame(line, x));
    ends.forEach((fr, i) => {
      const g = this.bogies[i];
      g.position.copy(fr.o);
      g.rotation.set(-fr.p.cant + (i === 0 ? state.b1 : state.b2), fr.p.heading, 0);
    });
    const mid = trackFrame(line, s);
    const chord = ends[0].o.clone().sub(ends[1].o);
    const heading = Math.atan2(-chord.z, chord.x) + state.body[2];
    const y = state.body[0];
    this.body.position.copy(mid.o).addScaledVector(mid.l, y).addScaledVector(mid.u, this.pivot);
    this.body.rotation.set(-mid.p.cant + state.body[1], heading, 0);
    return mid;
  }
}

// The horizon: a ring of hills far away, drawn without fog, moved with the camera.
function hills(scene) {
  const hills = [], colour = [];
  const n = 180, radius = 7000;
  const rnd = random(7);
  let h0 = 0;
  for (let i = 0; i <= n; i++) {
    const a = (i / n) * Math.PI * 2;
    h0 = i === n ? hills[4] : 120 + 260 * rnd() * rnd() + 0.5 * h0; // closed: the last top is the first
    hills.push(Math.cos(a) * radius, -40, Math.sin(a) * radius, Math.cos(a) * radius, h0, Math.sin(a) * radius);
    colour.push(0.42, 0.52, 0.50, 0.55, 0.64, 0.66);
  }
  const index = [];
  for (let i = 0; i < n; i++) index.push(2 * i, 2 * i + 2, 2 * i + 1, 2 * i + 1, 2 * i + 2, 2 * i + 3);
  const hg = new THREE.BufferGeometry();
  hg.setAttribute('position', new THREE.Float32BufferAttribute(hills, 3));
  hg.setAttribute('color', new THREE.Float32BufferAttribute(colour, 3));
  hg.setIndex(index);
  const ridge = new THREE.Mesh(hg, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide, fog: false, depthWrite: false }));
  scene.add(ridge);
  return [ridge];
}

// The render resolution per CSS pixel: `fixed` (0.25–1), or adaptive when null — every
// SCALE_WINDOW ms the median frame interval moves it down (the pixel count in proportion
// to the time over budget) or up by 0.1, within SCALE_MIN…1.
export class Resolution {
  constructor(renderer, fixed) {
    this.renderer = renderer;
    this.adaptive = fixed === null;
    this.scale = this.adaptive ? 1 : fixed;
    this.intervals = [];
    this.windowStart = null;
    this.last = null;
  }

  frame(now) {
    if (this.last !== null) this.intervals.push(now - this.last);
    this.last = now;
    if (!this.adaptive) return;
    if (this.windowStart === null) this.windowStart = now;
    if (now - this.windowStart < SCALE_WINDOW || this.intervals.length < 5) return;
    const sorted = this.intervals.slice().sort((a, b) => a - b);
    const median = sorted[sorted.length >> 1];
    this.intervals.length = 0;
    this.windowStart = now;
    let next = this.scale;
    if (median > FRAME_SLOW) next = this.scale * Math.sqrt((0.8 * FRAME_SLOW) / median);
    else if (median < FRAME_FAST) next = this.scale + 0.1;
    next = Math.min(Math.max(Math.round(next * 20) / 20, SCALE_MIN), 1);
    if (next !== this.scale) {
      this.scale = next;
      this.apply();
      this.last = null; // the resize's own frame is not a sample
    }
  }

  apply() {
    this.renderer.setPixelRatio(this.scale * Math.min(window.devicePixelRatio || 1, 1));
  }
}

export class View3D {
  // options: camera "cab" | "outside", fov (horizontal degrees), scale (render
  // resolution per CSS pixel, 0.25–1, the image scaled up; null: adaptive), dome (null:
  // the flat view; else /api/dome's options: the image resampled for the dome screen,
  // kept in the drawing buffer so that it can be read back).
  constructor(container, options) {
    this.container = container;
    this.mode = options.camera === 'outside' ? 'outside' : 'cab';
    this.fov = options.fov;
    this.dome = options.dome ? new DomeOutput(options.dome) : null;
    this.renderer = new THREE.WebGLRenderer({ antialias: false, powerPreference: "high-performance",
                                              preserveDrawingBuffer: this.dome !== null });
    this.resolution = new Resolution(this.renderer, options.scale);
    this.resolution.apply();
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.appendChild(this.renderer.domElement);
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.3, 12000);
    this.scene = new THREE.Scene();
    this.scene.fog = new THREE.Fog(HORIZON, 400, 4000);
    this.scene.add(new THREE.HemisphereLight(0xe8f0ff, 0x4a5a3a, 1.6));
    const sun = new THREE.DirectionalLight(0xfff4e0, 1.8);
    sun.position.set(0.4, 1, 0.3);
    this.scene.add(sun);
    this.scene.background = SKY;
    this.backdrop = hills(this.scene);
    this.pattern = null; // the dome's alignment grid: fixed to the cab ('grid') or level ('level')
    if (this.dome && ['grid', 'level'].includes(options.dome.pattern)) {
      this.pattern = alignmentGrid();
      this.patternFrame = options.dome.pattern;
      this.scene.add(this.pattern);
    }
    this.clock = new SimClock();
    this.state = null;
    this.line = null;
    this.frames = 0;
    this.fpsStart = performance.now();
    this.fpsValue = null;
    window.addEventListener('resize', () => this.resize());
    this.resize();
  }

  setScenario(lineData, vehicle, runEnd) {
    if (this.world) this.scene.remove(this.world);
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.line = new LineGeometry(lineData);
    this.track = new Track(this.world, this.line, lineData.rail_spacing);
    this.car = new Car(this.world, vehicle);
    this.vehicle = vehicle;
    // where a train standing at the end of the run (car centre 1 m short) has its front
    // end, plus a gap
    this.bufferAt = runEnd - 1 + vehicle.length / 2 + BUFFER_GAP;
    this.buffer = bufferStop(this.world, this.line, this.bufferAt, lineData.rail_spacing);
    this.track.end = Math.max(this.bufferAt + TRACK_PAST_BUFFER, runEnd);
    const xs = lineData.x.filter((v) => v !== null), ys = lineData.y.filter((v) => v !== null);
    const cx = (Math.min(...xs) + Math.max(...xs)) / 2, cy = (Math.min(...ys) + Math.max(...ys)) / 2;
    const size = Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys)) + 20000;
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(size, size),
      new THREE.MeshBasicMaterial({ color: GRASS })); // flat: a texture here would cost a software renderer half its frame
    ground.rotation.x = -Math.PI / 2;
    ground.position.set(cx, Math.min(...lineData.elevation) - 0.8, -cy);
    this.world.add(ground);
  }

  sample(d) {
    this.clock.arrive(d.t);
    this.state = d;
  }

  reset() {
    this.state = null;
    this.clock = new SimClock();
  }

  setMode(mode) { this.mode = mode; this.resize(); }

  setFov(degrees) { this.fov = degrees; this.resize(); }

  resize() {
    let w = this.container.clientWidth || window.innerWidth, h = this.container.clientHeight || window.innerHeight;
    if (this.dome) [w, h] = this.dome.fit(w, h);
    this.renderer.setSize(w, h);
    const aspect = w / h;
    this.camera.aspect = aspect;
    const horizontal = (this.fov * Math.PI) / 180;
    this.camera.fov = (2 * Math.atan(Math.tan(horizontal / 2) / aspect) * 180) / Math.PI;
    this.camera.updateProjectionMatrix();
  }

  // Position (m) and state now, extrapolated from the newest sample (at most EXTRAPOLATE
  // s: a page that handles its messages late, between slow frames, still draws the
  // simulation's present; a stream that stops leaves the train standing).
  extrapolated() {
    const d = this.state;
    const dt = Math.min(Math.max(this.clock.now() - d.t, 0), EXTRAPOLATE);
    const moving = d.flags & 2 ? 0 : dt; // not while paused (the train frozen)
    return { s: d.s + d.v * moving + 0.5 * d.a * moving * moving, dt: moving };
  }

  // The alignment grid around the eye, turned with the driver ('grid') or with the car's
  // heading only, level ('level': its equator is the true horizon).
  placePattern() {
    this.pattern.position.copy(this.camera.position);
    if (this.patternFrame === 'level' && this.car && this.state) {
      this.pattern.quaternion.setFromAxisAngle(new THREE.Vector3(0, 1, 0), this.car.body.rotation.y).multiply(LOOK_FORWARD);
    } else {
      this.pattern.quaternion.copy(this.camera.quaternion);
    }
  }

  // One frame. The sample drawn by the previous frame counts as shown now: its frame has
  // been drawn by the time the browser starts the next one (render only queues the work).
  frame() {
    const now = performance.now(), wall = epochMs();
    if (this.drawn) shown(this.drawn);
    this.resolution.frame(now);
    if (this.line && this.state) {
      const d = this.state;
      const { s, dt } = this.extrapolated();
      logFrame(wall, d.t + dt, d.t);
      const body = d.body.slice();
      body[1] += body[4] * Math.min(dt, 0.05);
      this.track.update(s);
      const mid = this.car.place(this.line, s, { ...d, body });
      this.car.body.visible = this.mode !== 'cab'; // the driver does not see his own car
      if (this.mode === 'cab') { // fixed to the car body, looking along its +x
        const eye = new THREE.Vector3(this.vehicle.length / 2 - 2.2, EYE - this.car.pivot, 0);
        this.car.body.updateMatrixWorld();
        this.camera.position.copy(eye.applyMatrix4(this.car.body.matrixWorld));
        this.camera.quaternion.copy(this.car.body.quaternion).multiply(LOOK_FORWARD);
      } else {
        const out = mid.p.curvature >= 0 ? -1 : 1; // outer side of the curve
        const ahead = trackFrame(this.line, s + 32);
        this.camera.position.copy(ahead.o).addScaledVector(ahead.l, out * 9).add(new THREE.Vector3(0, 3.2, 0));
        this.camera.up.set(0, 1, 0);
        this.camera.lookAt(mid.o.clone().add(new THREE.Vector3(0, 2.0, 0)));
      }
      for (const m of this.backdrop) m.position.set(this.camera.position.x, 0, this.camera.position.z);
    }
    if (this.pattern) this.placePattern();
    if (this.dome) this.dome.render(this.renderer, this.scene, this.camera);
    else this.renderer.render(this.scene, this.camera);
    this.drawn = this.state;
    this.frames++;
    stats.frames++;
    if (now - this.fpsStart >= 2000) {
      this.fpsValue = (this.frames * 1000) / (now - this.fpsStart);
      this.frames = 0;
      this.fpsStart = now;
    }
  }
}

// The dome page's options from /api/dome (validated there), or null for the flat view;
// a bad query shows its error and throws.
async function domeOptions(params) {
  if (params.get('projection') !== 'dome') return null;
  const reply = await fetch(`/api/dome${location.search}`);
  const body = await reply.json();
  if (!reply.ok) {
    const lost = document.getElementById('lost');
    lost.hidden = false;
    lost.textContent = `${body.field}: ${body.message}`;
    lost.dataset.error = lost.textContent;
    throw new Error(lost.textContent);
  }
  return body;
}

// The stand-alone view page: full window, keys c (camera), w (wide), f (full screen).
export async function startViewPage() {
  const params = new URLSearchParams(location.search);
  const dome = await domeOptions(params);
  const wide = params.get('wide') === '1';
  const fov = Number(params.get('fov')) || (wide ? 120 : 80);
  const container = document.getElementById('view');
  const fixed = Number(params.get('scale'));
  const scale = params.has('scale') && fixed > 0 ? Math.min(Math.max(fixed, 0.25), 1) : null; // else adaptive
  const view = new View3D(container, { camera: params.get('camera') || 'cab', fov, scale, dome });
  const hud = document.getElementById('hud');
  let lineGeneration = null;
  const loadScenario = async (config) => {
    if (config.line_url === lineGeneration) return;
    lineGeneration = config.line_url;
    const data = await (await fetch(config.line_url)).json();
    view.setScenario(data, config.vehicle, config.run_end);
  };
  const lost = document.getElementById('lost'), runstate = document.getElementById('runstate');
  let linkUp = false, run = { state: null, connected: false };
  const showRun = (r) => {
    run = r;
    lost.hidden = linkUp && r.connected;
    if (!linkUp) return;
    lost.textContent = 'simulator not connected';
    runstate.textContent = r.state === 'RUNNING' || !r.state ? '' : r.state === 'ARRIVED' ? 'ARRIVED · end of line' : r.state;
  };
  const link = new Link('view', {
    opened: () => { linkUp = true; },
    closed: (delay) => {
      linkUp = false;
      lost.hidden = false;
      lost.textContent = `gateway not connected · retrying in ${delay} s`;
    },
    hello: (m) => { view.reset(); loadScenario(m.config); const h = m.history; if (h.length) view.sample(h[h.length - 1]); showRun(m.run); },
    scenario: (m) => { view.reset(); loadScenario(m.config); },
    sample: (m) => { view.sample(m.d); remember(m.d); },
    reset: () => view.reset(),
    run: (m) => { if (m.state !== run.state) view.clock.resync(); showRun(m); },
  });
  window.railrideViewRun = () => ({ run, linkUp, lost: lost.hidden ? null : lost.textContent });
  setInterval(() => {
    if (view.fpsValue !== null) {
      const recent = stats.delays.slice(-100);
      link.send({ type: 'fps', fps: Math.round(view.fpsValue * 10) / 10, scale: view.resolution.scale,
                  delay_ms: recent.length ? Math.round(recent.reduce((a, b) => a + b, 0) / recent.length) : null });
    }
  }, 2000);
  const toggleFull = () => (document.fullscreenElement ? document.exitFullscreen() : document.documentElement.requestFullscreen());
  document.getElementById('full').onclick = toggleFull;
  document.getElementById('camera').onclick = () => view.setMode(view.mode === 'cab' ? 'outside' : 'cab');
  document.getElementById('wide').onclick = () => view.setFov(view.fov >= 110 ? 80 : 120);
  window.addEventListener('keydown', (e) => {
    if (e.key === 'f') toggleFull();
    if (e.key === 'c') view.setMode(view.mode === 'cab' ? 'outside' : 'cab');
    if (e.key === 'w') view.setFov(view.fov >= 110 ? 80 : 120);
  });
  const optics = !dome ? null // the flat view's field of view changes with the w key
    : dome.kind === 'fisheye' ? `dome fisheye ${Math.round((dome.aperture * 180) / Math.PI)}°, tilt ${Math.round((dome.tilt * 180) / Math.PI)}°`
      : `dome projector ${dome.name}`;
  const loop = () => {
    view.frame();
    const d = view.state;
    if (d) {
      hud.textContent = `${(3.6 * d.v).toFixed(0)} km/h   km ${d.km.toFixed(3)}   tilt ${(d.roll * 180 / Math.PI).toFixed(1)}°   ${view.mode}   ${optics || `FOV ${view.fov}°`}   ${view.fpsValue ? view.fpsValue.toFixed(0) + ' fps' : ''}   ${(100 * view.resolution.scale).toFixed(0)} % resolution${view.resolution.adaptive ? ' (auto)' : ''}`;
    }
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  window.railrideView = view;
}

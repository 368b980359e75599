// The visualisation system's 3D view (the world: world3d.js). The camera is either the
// driver's eye, fixed to the car body (so the horizon rolls with the body's roll: cant
// plus suspension roll plus tilt, as the driver feels it), or outside, ahead of the car
// on the outer side of the curve. The train is moved every frame from the newest state
// extrapolated in simulation time (common.js SimClock: the same instant on every page of
// one stream); the network brings ~50 states a second. The dome pages resample the
// driver's view for the dome screen (dome.js).
import * as THREE from './vendor/three.module.min.js';
import { LineGeometry, Link, SimClock, epochMs, logFrame, remember, shown, stats } from './common.js';
import { DomeOutput, alignmentGrid } from './dome.js';
import { BUFFER_GAP, Car, GRASS, TRACK_PAST_BUFFER, Track, bufferStop, hills, trackFrame } from './world3d.js';

const EYE = 2.7; // m, driver's eye above rail
const EXTRAPOLATE = 1.0; // s: the longest the train is moved on past its newest sample
const SKY = new THREE.Color(0x9cc2e6);
const HORIZON = new THREE.Color(0xc9dcea);
// Adaptive render resolution: the pixel ratio (per CSS pixel) follows the frame interval
// so that a slow or software GPU still draws some 40 frames a second (the display delay is
// about two frame intervals); a fast one stays at 1.
const FRAME_SLOW = 26; // ms: over this (median of a window), lower the resolution
const FRAME_FAST = 18; // ms: under this, raise it
const SCALE_MIN = 0.4;
const SCALE_WINDOW = 1000; // ms of frames per decision
const LOOK_FORWARD = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), -Math.PI / 2); // camera −z onto +x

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

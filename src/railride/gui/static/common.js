// Shared by the operator GUI and the 3D view: the WebSocket link to the gateway, the
// simulation clock used to extrapolate between samples, the line geometry, and the
// display-delay statistics (window.railride) that the benchmark reads.

export const stats = { delays: [], frames: 0, samples: 0, latest: null, history: [], errors: [], drawn: [] };
const HISTORY = 3000; // samples kept in stats.history (60 s at 50 Hz)
const DRAWN = 3000; // frames kept in stats.drawn
window.railride = stats;

// One WebSocket to the gateway, reconnecting with back-off (0.5 s doubling to 10 s, back
// to 0.5 s once connected: a lost gateway costs the console one line per attempt, not a
// flood); `request` resolves with the reply. handlers.closed(delay_s, reason) on each loss.
const RETRY_FIRST = 0.5, RETRY_MAX = 10; // s

export class Link {
  constructor(kind, handlers) {
    this.kind = kind;
    this.handlers = handlers;
    this.nextId = 1;
    this.pending = new Map();
    this.retry = RETRY_FIRST;
    this.attempts = 0;
    this.connect();
  }

  connect() {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    const ws = new WebSocket(`${scheme}://${location.host}/ws?kind=${this.kind}`);
    this.ws = ws;
    this.attempts++;
    ws.onmessage = (event) => {
      const message = JSON.parse(event.data);
      if (message.id && this.pending.has(message.id)) {
        this.pending.get(message.id)(message);
        this.pending.delete(message.id);
      }
      const handler = this.handlers[message.type];
      if (handler) handler(message);
    };
    ws.onopen = () => {
      this.retry = RETRY_FIRST;
      if (this.handlers.opened) this.handlers.opened();
    };
    ws.onclose = (event) => {
      for (const resolve of this.pending.values()) {
        resolve({ type: 'error', field: 'connection', message: 'connection: the gateway went away' });
      }
      this.pending.clear();
      const delay = this.retry;
      this.retry = Math.min(this.retry * 2, RETRY_MAX);
      if (this.handlers.closed) this.handlers.closed(delay, event.reason || '');
      setTimeout(() => this.connect(), delay * 1000);
    };
  }

  send(message) {
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(message));
  }

  request(message) {
    return new Promise((resolve) => {
      if (this.ws.readyState !== WebSocket.OPEN) {
        resolve({ type: 'error', field: 'connection', message: 'connection: not connected to the gateway' });
        return;
      }
      const id = this.nextId++;
      this.pending.set(id, resolve);
      this.ws.send(JSON.stringify({ ...message, id }));
    });
  }
}

// Simulation time against this browser's clock (s), the same on every page that gets the
// same stream: the offset (browser clock − simulation time) is the smallest seen over
// the arrivals (the least-delayed sample is the best estimate: a page busy drawing a
// frame handles its messages late, so the latest arrival would make its clock late by
// its own frame time), creeping up by at most CREEP s per s (clock drift). It resyncs
// when simulation time goes back (reset), after RESYNC_GAP s without a sample (pause,
// reconnect) and on `resync()` (a run-state change: after a pause simulation time is
// behind the wall clock by the pause).
const CREEP = 0.002; // s per s
const RESYNC_GAP = 2.0; // s
export class SimClock {
  constructor() {
    this.offset = null;
    this.lastArrival = -Infinity;
    this.lastSim = -Infinity;
  }

  arrive(simTime) {
    const now = performance.now() / 1000;
    const offset = now - simTime;
    if (this.offset === null || offset < this.offset || now - this.lastArrival > RESYNC_GAP
        || simTime < this.lastSim) {
      this.offset = offset;
    } else {
      this.offset = Math.min(this.offset + CREEP * (now - this.lastArrival), offset);
    }
    this.lastArrival = now;
    this.lastSim = simTime;
  }

  resync() {
    this.offset = null;
  }

  now() { // (after a resync, until the next sample: that of the last one, no extrapolation)
    return this.offset === null ? this.lastSim : performance.now() / 1000 - this.offset;
  }
}

// The line as sent by /api/line: arrays every `spacing` m, read by linear interpolation.
export class LineGeometry {
  constructor(data) {
    this.data = data;
    this.spacing = data.spacing;
    this.n = data.s.length;
    this.length = data.length;
  }

  at(s) {
    const d = this.data;
    const x = Math.min(Math.max(s / this.spacing, 0), this.n - 1.000001);
    const i = Math.floor(x);
    const f = x - i;
    const lerp = (a) => a[i] + (a[i + 1] - a[i]) * f;
    let px = lerp(d.x), py = lerp(d.y), heading = lerp(d.heading);
    if (s < 0 || s > this.length) { // beyond the ends: straight on
      const over = s < 0 ? s : s - this.length;
      px += over * Math.cos(heading);
      py += over * Math.sin(heading);
    }
    return { x: px, y: py, heading, cant: lerp(d.cant_angle), elevation: lerp(d.elevation),
             curvature: lerp(d.curvature) };
  }
}

// Epoch milliseconds now, on the clock the gateway's `tw` stamps use.
export function epochMs() {
  return performance.timeOrigin + performance.now();
}

// Keep a sample in stats.history (what the tests and the benchmark read).
export function remember(sample) {
  stats.latest = sample;
  stats.samples++;
  stats.history.push(sample);
  if (stats.history.length > HISTORY + 500) stats.history.splice(0, 500);
}

// Record the delay from a sample's creation (its `tw`) to now, once per sample.
export function shown(sample) {
  if (!sample || sample.__shown) return;
  sample.__shown = true;
  const delay = epochMs() - sample.tw;
  if (stats.delays.length < 200000) stats.delays.push(delay);
}

// Record what a 3D view's frame drew: [epoch ms at the frame's start, the simulation time
// drawn (s), the simulation time of the sample it was extrapolated from (s)]; the last
// DRAWN frames (what the tests compare across the pages of one dome, and the benchmark).
export function logFrame(wallMs, simTime, sampleTime) {
  stats.drawn.push([wallMs, simTime, sampleTime]);
  if (stats.drawn.length > DRAWN + 500) stats.drawn.splice(0, 500);
}

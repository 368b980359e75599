// Time-series charts on uPlot (a canvas chart library made for streaming data): a rolling
// window of the last `span` seconds of simulation time, redrawn on demand.
/* global uPlot */

const COLOURS = ['#1f5fbf', '#7a7f8a', '#e07b00', '#8e44ad', '#1a7f37'];

// A y range around the data, at least `least` wide (flat data would give a hair-thin axis).
export function padded(least) {
  return (u, lo, hi) => {
    if (lo === null || hi === null) return [-least / 2, least / 2];
    const pad = Math.max((least - (hi - lo)) / 2, (hi - lo) * 0.08);
    return [lo - pad, hi + pad];
  };
}

// series: [{label, dash?, colour?}], values pushed in the same order; `least` (unit of
// the axis) the smallest y range shown.
export class Chart {
  constructor(element, title, unit, series, least = 1, keep = 60) {
    this.keep = keep;
    this.data = [[], ...series.map(() => [])];
    this.end = 0;
    this.span = 30;
    const width = Math.max(element.clientWidth - 10, 300);
    this.plot = new uPlot({
      title, width, height: 150,
      scales: { x: { time: false, range: () => [this.end - this.span, this.end] }, y: { range: padded(least) } },
      series: [{ label: 't (s)' }, ...series.map((s, i) => ({
        label: s.label, stroke: s.colour || COLOURS[i % COLOURS.length], width: s.width || 1.5,
        dash: s.dash ? [6, 4] : undefined, points: { show: false }, spanGaps: false,
      }))],
      axes: [{ label: 'simulation time (s)', size: 34 }, { label: unit, size: 52 }],
      legend: { live: false },
      cursor: { show: false },
    }, this.data, element);
    window.addEventListener('resize', () => this.plot.setSize({ width: Math.max(element.clientWidth - 10, 300), height: 150 }));
  }

  clear() {
    for (const a of this.data) a.length = 0;
  }

  push(t, values) {
    this.data[0].push(t);
    values.forEach((v, i) => this.data[i + 1].push(v === undefined ? null : v));
    if (this.data[0].length > 1 && this.data[0][0] < t - this.keep - 5) {
      const cut = this.data[0].findIndex((x) => x >= t - this.keep);
      for (const a of this.data) a.splice(0, cut);
    }
  }

  draw(end, span = 30) {
    this.end = end;
    this.span = span;
    this.plot.setData(this.data);
  }
}

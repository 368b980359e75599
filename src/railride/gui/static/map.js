// Plan view of the line: the whole line drawn once (curves in orange, a tick every
// kilometre), the train as a red dot at its position, redrawn on demand.

export class LineMap {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.base = document.createElement('canvas');
    this.base.width = canvas.width;
    this.base.height = canvas.height;
    this.line = null;
  }

  setLine(data) {
    this.line = data;
    const xs = data.x, ys = data.y;
    const minX = Math.min(...xs), maxX = Math.max(...xs), minY = Math.min(...ys), maxY = Math.max(...ys);
    const pad = 16, w = this.canvas.width - 2 * pad, h = this.canvas.height - 2 * pad;
    const scale = Math.min(w / Math.max(maxX - minX, 1), h / Math.max(maxY - minY, 1));
    const ox = pad + (w - scale * (maxX - minX)) / 2, oy = pad + (h - scale * (maxY - minY)) / 2;
    this.toPx = (x, y) => [ox + (x - minX) * scale, this.canvas.height - (oy + (y - minY) * scale)];
    this.scale = scale;
    const ctx = this.base.getContext('2d');
    ctx.clearRect(0, 0, this.base.width, this.base.height);
    ctx.lineCap = 'round';
    const path = (from, to) => {
      ctx.beginPath();
      for (let i = from; i <= to; i++) {
        const [px, py] = this.toPx(xs[i], ys[i]);
        if (i === from) ctx.moveTo(px, py); else ctx.lineTo(px, py);
      }
      ctx.stroke();
    };
    ctx.strokeStyle = '#7a8494';
    ctx.lineWidth = 2;
    path(0, xs.length - 1);
    ctx.strokeStyle = '#e07b00';
    ctx.lineWidth = 3.5;
    for (const c of data.curves) path(Math.floor(c.btc / data.spacing), Math.min(Math.ceil(c.etc / data.spacing), xs.length - 1));
    ctx.fillStyle = '#394150';
    ctx.font = '10px system-ui, sans-serif';
    const firstKm = Math.ceil(data.start_km);
    for (let km = firstKm; km <= data.start_km + data.length / 1000; km++) {
      const i = Math.round(((km - data.start_km) * 1000) / data.spacing);
      if (i < 0 || i >= xs.length) continue;
      const [px, py] = this.toPx(xs[i], ys[i]);
      ctx.fillRect(px - 1.5, py - 1.5, 3, 3);
      ctx.fillText(String(km), px + 4, py - 3);
    }
    ctx.fillText('N ↑', this.base.width - 24, 12);
  }

  draw(s) {
    const ctx = this.ctx;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    if (!this.line) return;
    ctx.drawImage(this.base, 0, 0);
    const d = this.line;
    const i = Math.min(Math.max(Math.round(s / d.spacing), 0), d.x.length - 1);
    const [px, py] = this.toPx(d.x[i], d.y[i]);
    ctx.fillStyle = '#c62828';
    ctx.beginPath();
    ctx.arc(px, py, 5, 0, 2 * Math.PI);
    ctx.fill();
  }
}

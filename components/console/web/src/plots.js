// Live plots (uPlot) over the last WINDOW_S seconds of robot time: each series is fed
// (time, value) pairs as samples arrive and redrawn at the page's frame rate.
import uPlot from "uplot";

const WINDOW_S = 10;
const MAX_POINTS = 2000;
const COLORS = ["#4d8fe0", "#e07b4d", "#3fb36b", "#c65de0"];

class Plot {
  constructor(parent, title, series) {
    this.t = [];
    this.ys = series.map(() => []);
    this.dirty = false;
    const el = document.createElement("div");
    parent.appendChild(el);
    this.plot = new uPlot(
      {
        title,
        width: Math.max(300, parent.clientWidth - 16),
        height: 130,
        scales: { x: { time: false } },
        axes: [
          { stroke: "#7c8594", grid: { stroke: "#262b33" } },
          { stroke: "#7c8594", grid: { stroke: "#262b33" }, size: 50 },
        ],
        series: [{ label: "t [s]" }, ...series.map((label, i) => ({ label, stroke: COLORS[i], width: 1.5 }))],
      },
      [this.t, ...this.ys],
      el,
    );
  }

  push(tS, values) {
    if (this.t.length && tS < this.t[this.t.length - 1]) {
      // time went back (a new simulation): start over
      this.t.length = 0;
      for (const y of this.ys) y.length = 0;
    }
    this.t.push(tS);
    values.forEach((v, i) => this.ys[i].push(Number.isFinite(v) ? v : null));
    let drop = 0;
    while (drop < this.t.length && (this.t[drop] < tS - WINDOW_S || this.t.length - drop > MAX_POINTS)) drop++;
    if (drop) {
      this.t.splice(0, drop);
      for (const y of this.ys) y.splice(0, drop);
    }
    this.dirty = true;
  }

  draw() {
    if (!this.dirty) return;
    this.dirty = false;
    this.plot.setData([this.t, ...this.ys]);
  }

  resize(width) {
    this.plot.setSize({ width, height: 130 });
  }
}

export class Plots {
  constructor(parent) {
    this.parent = parent;
    this.tilt = new Plot(parent, "tilt", ["theta [rad]", "theta_dot [rad/s]"]);
    this.velocity = new Plot(parent, "velocity", ["v [m/s]", "omega [rad/s]", "v ref [m/s]"]);
    this.height = new Plot(parent, "leg height", ["h [m]", "h ref [m]"]);
    this.torque = new Plot(parent, "torques", ["wheel L [Nm]", "wheel R [Nm]", "hip L [Nm]", "hip R [Nm]"]);
    this.all = [this.tilt, this.velocity, this.height, this.torque];
    new ResizeObserver(() => {
      for (const p of this.all) p.resize(Math.max(300, parent.clientWidth - 16));
    }).observe(parent);
  }

  draw() {
    for (const p of this.all) p.draw();
  }
}

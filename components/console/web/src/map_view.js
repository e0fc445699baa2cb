// The planner's map on a 2D canvas: the occupancy grid assembled from its `map` tiles, the path,
// the current goal and the robot's pose, in the planner's map frame (x right, y up). A click on
// the map picks a goal there; a press dragged before letting go picks the final heading too.
//
// Tiles (navigation.idl MapTile): 32 x 32 cells, cell (i, j) of a tile is cells[j * 32 + i] and
// the map's cell (tile_x * 32 + i, tile_y * 32 + j); the map's cell (0, 0) has its lower-left
// corner at (origin_x_m, origin_y_m); the last row and column of tiles may be partial.

const TILE = 32;
const MAX_CELLS = 1 << 26; // the planner's own limit on a grid
export const MAP_COLOURS = {
  unknown: [38, 43, 51],
  free: [86, 98, 122],
  occupied: [236, 239, 244],
};
const DRAG_PX = 8; // a press moved further than this before letting go sets the final heading
const MIN_SCALE = 4; // px per m
const MAX_SCALE = 400;
const RENDER_PERIOD_MS = 100; // a map: the 3D view shows the motion
const POSE_PX = 0.5; // the robot moved less than this since the last drawing: not redrawn

const rgb = (c) => `rgb(${c[0]}, ${c[1]}, ${c[2]})`;

export class MapView {
  // onPick(x, y, heading): a click (heading null) or a press dragged to a heading (rad).
  constructor(canvas, onPick) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.onPick = onPick;
    this.enabled = false; // picking goals: operators only
    this.info = null; // {resolution, originX, originY, width, height}
    this.cells = null; // Int8Array(width * height), -1 unknown, 0 free, 100 occupied
    this.image = null; // a canvas of width x height pixels, row j = the map's row j
    this.tiles = new Map(); // tile index -> {revision, free, occupied}
    this.received = 0;
    this.revision = 0;
    this.counts = { free: 0, occupied: 0 };
    this.pose = null; // {x, y, yaw}
    this.drawnPose = null; // the pose of the last drawing
    this.path = null; // [[x, y], ...]
    this.goal = null; // {x: [...], y: [...], heading: null | rad}
    this.follow = true;
    this.centre = { x: 0, y: 0 };
    this.scale = 60; // px per m
    this.press = null; // {x, y (world), px, py (canvas px), heading}
    this.cursor = null; // the pointer's map coordinates
    this.dirty = true;
    this.lastRenderMs = -Infinity;
    // The canvas's size in CSS px, kept by a ResizeObserver: measuring it while drawing would
    // force a layout of the page in every frame.
    this.size = { w: canvas.clientWidth || 1, h: canvas.clientHeight || 1 };
    new ResizeObserver(([e]) => {
      this.size = { w: e.contentRect.width || 1, h: e.contentRect.height || 1 };
      this.dirty = true;
    }).observe(canvas);
    this.wire();
  }

  // ---- the map ----

  onTile(m) {
    const info = { resolution: m.resolution_m, originX: m.origin_x_m, originY: m.origin_y_m,
      width: m.width_cells, height: m.height_cells };
    if (!(info.resolution > 0) || info.width <= 0 || info.height <= 0 || info.width * info.height > MAX_CELLS) return false;
    const i0 = m.tile_x * TILE;
    const j0 = m.tile_y * TILE;
    if (i0 >= info.width || j0 >= info.height) return false;
    const same = this.info && ["resolution", "originX", "originY", "width", "height"].every((k) => this.info[k] === info[k]);
    if (!same) this.reset(info);
    const tilesX = Math.ceil(info.width / TILE);
    const index = m.tile_y * tilesX + m.tile_x;
    const held = this.tiles.get(index);
    if (held && held.revision > m.revision) return false; // an older cut of a tile already held
    const w = Math.min(TILE, info.width - i0);
    const h = Math.min(TILE, info.height - j0);
    const px = new ImageData(w, h);
    let free = 0;
    let occupied = 0;
    for (let j = 0; j < h; ++j) {
      for (let i = 0; i < w; ++i) {
        const v = m.cells[j * TILE + i];
        const value = v === 0 ? 0 : v === 100 ? 100 : -1;
        this.cells[(j0 + j) * info.width + i0 + i] = value;
        if (value === 0) free++;
        else if (value === 100) occupied++;
        const c = value === 0 ? MAP_COLOURS.free : value === 100 ? MAP_COLOURS.occupied : MAP_COLOURS.unknown;
        const k = (j * w + i) * 4;
        px.data[k] = c[0];
        px.data[k + 1] = c[1];
        px.data[k + 2] = c[2];
        px.data[k + 3] = 255;
      }
    }
    this.image.getContext("2d").putImageData(px, i0, j0);
    this.counts.free += free - (held?.free ?? 0);
    this.counts.occupied += occupied - (held?.occupied ?? 0);
    this.tiles.set(index, { revision: m.revision, free, occupied });
    this.received++;
    this.revision = Math.max(this.revision, m.revision);
    this.dirty = true;
    return true;
  }

  // A map of another size, origin or resolution (a restarted planner, a loaded map): start over.
  reset(info) {
    this.info = info;
    this.cells = new Int8Array(info.width * info.height).fill(-1);
    this.image = document.createElement("canvas");
    this.image.width = info.width;
    this.image.height = info.height;
    const g = this.image.getContext("2d");
    g.fillStyle = rgb(MAP_COLOURS.unknown);
    g.fillRect(0, 0, info.width, info.height);
    this.tiles.clear();
    this.counts = { free: 0, occupied: 0 };
    this.revision = 0;
  }

  // The cell at (x, y) in the map frame: -1, 0, 100, or null outside the map (or no map yet).
  cell(x, y) {
    if (!this.info) return null;
    const i = Math.floor((x - this.info.originX) / this.info.resolution);
    const j = Math.floor((y - this.info.originY) / this.info.resolution);
    if (i < 0 || j < 0 || i >= this.info.width || j >= this.info.height) return null;
    return this.cells[j * this.info.width + i];
  }

  summary() {
    const i = this.info;
    return {
      tiles: this.received,
      tilesHeld: this.tiles.size,
      known: this.counts.free + this.counts.occupied,
      free: this.counts.free,
      occupied: this.counts.occupied,
      revision: this.revision,
      width: i ? i.width : 0,
      height: i ? i.height : 0,
      resolution: i ? i.resolution : 0,
      origin: i ? [i.originX, i.originY] : null,
    };
  }

  setPose(pose) {
    this.pose = pose;
    const d = this.drawnPose;
    if (!d || !pose || Math.hypot(pose.x - d.x, pose.y - d.y) * this.scale > POSE_PX || Math.abs(pose.yaw - d.yaw) > 0.01) this.dirty = true;
  }
  setPath(points) {
    this.path = points;
    this.dirty = true;
  }
  setGoal(goal) {
    this.goal = goal;
    this.dirty = true;
  }
  setEnabled(on) {
    if (on === this.enabled) return;
    this.enabled = on;
    this.canvas.classList.toggle("disabled", !on);
    if (!on) this.press = null;
    this.dirty = true;
  }
  setFollow(on) {
    this.follow = on;
    this.dirty = true;
  }
  // The whole map in view (stops following the robot).
  fit() {
    const i = this.info;
    if (!i) return;
    this.follow = false;
    this.centre = { x: i.originX + (i.width * i.resolution) / 2, y: i.originY + (i.height * i.resolution) / 2 };
    this.scale = clampScale(0.95 * Math.min(this.size.w / (i.width * i.resolution), this.size.h / (i.height * i.resolution)));
    this.dirty = true;
  }

  // ---- canvas coordinates (CSS px from the canvas's top left, as last drawn) ----

  toScreen(x, y) {
    return { x: this.size.w / 2 + (x - this.centre.x) * this.scale, y: this.size.h / 2 - (y - this.centre.y) * this.scale };
  }
  toWorld(px, py) {
    return { x: this.centre.x + (px - this.size.w / 2) / this.scale, y: this.centre.y - (py - this.size.h / 2) / this.scale };
  }

  wire() {
    const c = this.canvas;
    const at = (ev) => {
      const r = c.getBoundingClientRect();
      return { px: ev.clientX - r.left, py: ev.clientY - r.top };
    };
    c.addEventListener("pointerdown", (ev) => {
      if (!this.enabled || ev.button !== 0) return;
      const { px, py } = at(ev);
      this.press = { ...this.toWorld(px, py), px, py, heading: null };
      c.setPointerCapture(ev.pointerId);
    });
    c.addEventListener("pointermove", (ev) => {
      const { px, py } = at(ev);
      this.cursor = this.toWorld(px, py);
      this.dirty = true;
      if (this.press) {
        const dx = px - this.press.px;
        const dy = py - this.press.py;
        this.press.heading = Math.hypot(dx, dy) > DRAG_PX ? Math.atan2(-dy, dx) : null;
      }
    });
    c.addEventListener("pointerup", () => {
      const p = this.press;
      this.press = null;
      this.dirty = true;
      if (p && this.enabled) this.onPick(p.x, p.y, p.heading);
    });
    c.addEventListener("pointercancel", () => {
      this.press = null;
      this.dirty = true;
    });
    c.addEventListener("pointerleave", () => {
      this.cursor = null;
      this.dirty = true;
    });
    c.addEventListener("wheel", (ev) => {
      ev.preventDefault();
      this.scale = clampScale(this.scale * Math.pow(1.2, -ev.deltaY / 100));
      this.dirty = true;
    }, { passive: false });
  }

  // ---- drawing ----

  // Draws when something changed, at most every RENDER_PERIOD_MS.
  render(nowMs) {
    if (!this.dirty || nowMs - this.lastRenderMs < RENDER_PERIOD_MS) return;
    this.dirty = false;
    this.lastRenderMs = nowMs;
    const c = this.canvas;
    const r = { width: this.size.w, height: this.size.h };
    if (this.pose) {
      this.drawnPose = this.pose;
      if (this.follow && !this.press) this.centre = { x: this.pose.x, y: this.pose.y };
    }
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(r.width * dpr));
    const h = Math.max(1, Math.round(r.height * dpr));
    if (c.width !== w || c.height !== h) {
      c.width = w;
      c.height = h;
    }
    const g = this.ctx;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = "#14171c";
    g.fillRect(0, 0, r.width, r.height);
    // The map frame: metres, y up.
    g.save();
    g.translate(r.width / 2, r.height / 2);
    g.scale(this.scale, -this.scale);
    g.translate(-this.centre.x, -this.centre.y);
    const px = 1 / this.scale; // one CSS pixel in metres
    const i = this.info;
    if (i) {
      g.imageSmoothingEnabled = false;
      g.drawImage(this.image, i.originX, i.originY, i.width * i.resolution, i.height * i.resolution);
    }
    this.drawGrid(g, r, px);
    if (this.path && this.path.length > 1) {
      g.strokeStyle = "#4d8fe0";
      g.lineWidth = 2 * px;
      g.lineJoin = "round";
      g.beginPath();
      this.path.forEach(([x, y], k) => (k === 0 ? g.moveTo(x, y) : g.lineTo(x, y)));
      g.stroke();
    }
    // The goal over the robot: thin strokes, so that a robot holding it still shows where it is.
    if (this.pose) this.drawRobot(g, this.pose, px);
    if (this.goal) this.drawGoal(g, this.goal, px, "#d9a72b");
    if (this.press) {
      this.drawGoal(g, { x: [this.press.x], y: [this.press.y], heading: this.press.heading }, px, "#f0d080");
    }
    g.restore();
    this.drawScale(g, r);
  }

  // Lines every metre (every 5 m when zoomed out).
  drawGrid(g, r, px) {
    const step = this.scale < 15 ? 5 : 1;
    const x0 = this.centre.x - r.width / 2 / this.scale;
    const x1 = this.centre.x + r.width / 2 / this.scale;
    const y0 = this.centre.y - r.height / 2 / this.scale;
    const y1 = this.centre.y + r.height / 2 / this.scale;
    g.strokeStyle = "rgba(255, 255, 255, 0.07)";
    g.lineWidth = px;
    g.beginPath();
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      g.moveTo(x, y0);
      g.lineTo(x, y1);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      g.moveTo(x0, y);
      g.lineTo(x1, y);
    }
    g.stroke();
  }

  drawGoal(g, goal, px, colour) {
    const n = goal.x.length;
    g.fillStyle = colour;
    for (let k = 0; k < n - 1; k++) {
      g.beginPath();
      g.arc(goal.x[k], goal.y[k], 4 * px, 0, 2 * Math.PI);
      g.fill();
    }
    const x = goal.x[n - 1];
    const y = goal.y[n - 1];
    const rad = Math.max(0.1, 7 * px);
    g.strokeStyle = colour;
    g.lineWidth = 2 * px;
    g.beginPath();
    g.arc(x, y, rad, 0, 2 * Math.PI);
    g.moveTo(x - 1.6 * rad, y);
    g.lineTo(x + 1.6 * rad, y);
    g.moveTo(x, y - 1.6 * rad);
    g.lineTo(x, y + 1.6 * rad);
    g.stroke();
    if (goal.heading !== null && goal.heading !== undefined) {
      const l = Math.max(0.4, 24 * px);
      const ex = x + l * Math.cos(goal.heading);
      const ey = y + l * Math.sin(goal.heading);
      g.beginPath();
      g.moveTo(x, y);
      g.lineTo(ex, ey);
      g.stroke();
      this.arrowHead(g, ex, ey, goal.heading, Math.max(0.08, 6 * px), colour);
    }
  }

  arrowHead(g, x, y, yaw, size, colour) {
    g.fillStyle = colour;
    g.beginPath();
    g.moveTo(x + size * Math.cos(yaw), y + size * Math.sin(yaw));
    g.lineTo(x + size * Math.cos(yaw + 2.5), y + size * Math.sin(yaw + 2.5));
    g.lineTo(x + size * Math.cos(yaw - 2.5), y + size * Math.sin(yaw - 2.5));
    g.closePath();
    g.fill();
  }

  // The robot: an arrow about its size (0.6 m long), at least 16 px.
  drawRobot(g, pose, px) {
    const k = Math.max(1, (16 * px) / 0.6);
    const pts = [[0.3, 0], [-0.3, 0.22], [-0.15, 0], [-0.3, -0.22]];
    const c = Math.cos(pose.yaw);
    const s = Math.sin(pose.yaw);
    g.fillStyle = "#3fb36b";
    g.strokeStyle = "#14171c";
    g.lineWidth = px;
    g.beginPath();
    pts.forEach(([bx, by], n) => {
      const x = pose.x + k * (c * bx - s * by);
      const y = pose.y + k * (s * bx + c * by);
      if (n === 0) g.moveTo(x, y);
      else g.lineTo(x, y);
    });
    g.closePath();
    g.fill();
    g.stroke();
  }

  drawScale(g, r) {
    const m = this.scale < 15 ? 5 : 1;
    const len = m * this.scale;
    g.strokeStyle = "#d8dde6";
    g.fillStyle = "#d8dde6";
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(10, r.height - 10);
    g.lineTo(10 + len, r.height - 10);
    g.stroke();
    g.font = "11px system-ui, sans-serif";
    g.fillText(`${m} m`, 14 + len, r.height - 6);
    if (this.cursor) g.fillText(`${this.cursor.x.toFixed(2)}, ${this.cursor.y.toFixed(2)} m`, 10, 16);
  }
}

function clampScale(s) {
  return Math.min(MAX_SCALE, Math.max(MIN_SCALE, s));
}

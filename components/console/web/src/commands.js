// What the page commands: one OperatorCommand state, sent at a fixed rate while this page is the
// source in control (or taking over), never faster, always within the robot's limits. The
// supervisor arbitrates (one source in control, a silent holder loses it) and the bridge bounds
// and re-stamps what it forwards; the page bounds what it sends as well.

export const LIMITS = { v: 2.2, omega: 1.1, hMin: 0.31, hMax: 0.66 };
export const SEND_PERIOD_MS = 50; // 20 Hz; the bridge forwards at most 100 samples/s a channel

const CONTROL_KEEP = 0;
const CONTROL_TAKE_OVER = 1;
const CONTROL_RELEASE = 2;

function clamp(x, lo, hi) {
  return Number.isFinite(x) ? Math.min(hi, Math.max(lo, x)) : 0;
}

export class Commander {
  constructor(connection) {
    this.conn = connection;
    this.active = false; // sending: this page holds control or is taking it
    this.control = CONTROL_KEEP; // the next command's control field
    this.enable = false;
    this.v = 0;
    this.omega = 0;
    this.h = 0.45;
    this.request = 0;
    // A fresh page must not repeat the id of an earlier page's request.
    this.requestId = Math.floor(Math.random() * 1e9);
    this.sent = 0;
    this.confirmed = false; // robot_mode has named this page the source in control
    this.lostControl = null; // why this page stopped sending: {to: source id, 0 when it was silent}
    this.afterRelease = null; // what runs once a release has been sent (releaseThen)
    this.timer = setInterval(() => this.tick(), SEND_PERIOD_MS);
  }

  takeOver(currentHeight) {
    this.afterRelease = null;
    if (Number.isFinite(currentHeight)) this.h = clamp(currentHeight, LIMITS.hMin, LIMITS.hMax);
    this.active = true;
    this.confirmed = false;
    this.lostControl = null;
    this.control = CONTROL_TAKE_OVER;
  }

  release() {
    if (!this.active) return;
    this.v = 0;
    this.omega = 0;
    this.control = CONTROL_RELEASE;
  }

  // Hands the robot over (a goal for the planner): `then` runs once this page's CONTROL_RELEASE
  // has gone out, at once when the page is not sending.
  releaseThen(then) {
    if (!this.active) {
      then();
      return;
    }
    this.release();
    this.afterRelease = then;
  }

  setEnable(on) {
    this.enable = on;
    if (!on) this.stopMotion();
  }

  stopMotion() {
    this.v = 0;
    this.omega = 0;
  }

  setVelocity(v, omega) {
    this.v = clamp(v, -LIMITS.v, LIMITS.v);
    this.omega = clamp(omega, -LIMITS.omega, LIMITS.omega);
  }

  setHeight(h) {
    this.h = clamp(h, LIMITS.hMin, LIMITS.hMax);
  }

  // REQUEST_* once: the supervisor acts on each request id once.
  ask(request) {
    this.request = request;
    this.requestId += 1;
  }

  // robot_mode says who holds control. Once it has named this page, anything else means the
  // page lost it: another source took over, or the supervisor heard nothing from the page for
  // its staleness time (a throttled tab, a slow link). The page then stops sending until its
  // operator takes over again, rather than sending commands the supervisor refuses.
  onControlSource(source, mine) {
    if (!this.active) return;
    if (source === mine) {
      this.confirmed = true;
      return;
    }
    if (this.control !== CONTROL_KEEP || !this.confirmed) return; // a take-over on its way
    this.active = false;
    this.confirmed = false;
    this.lostControl = { to: source };
  }

  tick() {
    if (!this.active || !this.conn.mayPublish) return;
    const msg = {
      header: { stamp_ns: 0n, seq: 0, source_id: 0 }, // the bridge writes the header
      v_m_s: this.v,
      omega_rad_s: this.omega,
      h_m: this.h,
      beta_rad: 0,
      enable: this.enable,
      request: this.request,
      request_id: this.requestId,
      control: this.control,
    };
    if (!this.conn.publish("operator_command", msg)) return;
    this.sent += 1;
    const released = this.control === CONTROL_RELEASE;
    this.control = CONTROL_KEEP;
    if (!released) return;
    this.active = false;
    const then = this.afterRelease;
    this.afterRelease = null;
    if (then) then();
  }
}

// A 3D view of the robot from its state estimate (what the robot itself believes; on a
// simulated robot the ground truth is drawn beside it as a ghost): the body pitched by theta
// about the wheel axle and rolled by roll, the legs from the hips to the axle at height h, the
// wheels, on a grid in the odometry frame. Z up, metres.
import * as THREE from "three";

const WHEEL_RADIUS = 0.1; // config/robot.yaml's wheel radius, near enough for a picture
const TRACK = 0.4; // track width
const BODY = [0.2, 0.32, 0.12]; // depth, width, height of the body box

function robotMeshes(color, opacity) {
  const mat = new THREE.MeshStandardMaterial({ color, transparent: opacity < 1, opacity });
  const root = new THREE.Group(); // at the axle midpoint, yawed by gamma
  const tilt = new THREE.Group(); // pitched by theta, rolled by roll, about the axle
  root.add(tilt);
  const body = new THREE.Mesh(new THREE.BoxGeometry(...BODY), mat);
  tilt.add(body);
  const legMat = new THREE.LineBasicMaterial({ color: 0xcfd6e0, transparent: opacity < 1, opacity });
  const legs = [];
  for (const side of [1, -1]) {
    const g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
    const line = new THREE.Line(g, legMat);
    tilt.add(line);
    legs.push({ side, line });
  }
  const wheels = [];
  for (const side of [1, -1]) {
    const w = new THREE.Mesh(new THREE.CylinderGeometry(WHEEL_RADIUS, WHEEL_RADIUS, 0.03, 24), mat);
    w.position.set(0, (side * TRACK) / 2, 0); // cylinder axis is Y: the axle
    root.add(w);
    wheels.push(w);
  }
  return { root, tilt, body, legs, wheels };
}

export class RobotView {
  constructor(element) {
    this.el = element;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    element.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x14171c);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 100);
    this.camera.up.set(0, 0, 1);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x333344, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(20, 40, 0x3a4250, 0x262b33);
    grid.rotation.x = Math.PI / 2; // the helper lies in XZ; the floor is XY
    this.scene.add(grid);
    this.robot = robotMeshes(0x4d8fe0, 1);
    this.ghost = robotMeshes(0xffffff, 0.25);
    this.ghost.root.visible = false;
    this.scene.add(this.robot.root, this.ghost.root);
    // What the view shows, for the page's readers (and its tests).
    this.shown = { pitch: null, roll: null, h: null, x: null, y: null, stampNs: null };
    new ResizeObserver(() => this.resize()).observe(element);
    this.resize();
  }

  resize() {
    const w = this.el.clientWidth || 400;
    const h = this.el.clientHeight || 300;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  static place(r, { x, y, gamma, theta, roll, h }) {
    r.root.position.set(x, y, WHEEL_RADIUS);
    r.root.rotation.set(0, 0, gamma);
    // theta > 0 leans forward (+x): a rotation about +y by +theta tips +z towards +x.
    r.tilt.rotation.set(roll, theta, 0, "YXZ");
    r.body.position.set(0, 0, h + BODY[2] / 2);
    for (const { side, line } of r.legs) {
      const p = line.geometry.attributes.position;
      p.setXYZ(0, 0, (side * TRACK) / 2 - side * 0.03, 0);
      p.setXYZ(1, 0, (side * BODY[1]) / 2, h);
      p.needsUpdate = true;
    }
  }

  // est: a StateEstimate; truth: a GroundTruth or null.
  update(est, truth, stampNs) {
    RobotView.place(this.robot, {
      x: est.x_m, y: est.y_m, gamma: est.gamma_rad, theta: est.theta_rad, roll: est.roll_rad, h: est.h_m,
    });
    this.shown = { pitch: est.theta_rad, roll: est.roll_rad, h: est.h_m, x: est.x_m, y: est.y_m, stampNs };
    if (truth) {
      this.ghost.root.visible = true;
      const [ax, ay, az] = truth.axle_midpoint_m;
      RobotView.place(this.ghost, {
        x: ax, y: ay, gamma: truth.gamma_rad, theta: truth.theta_rad, roll: truth.roll_rad, h: truth.h_m,
      });
      this.ghost.root.position.z = az;
    }
    // The camera follows the robot from behind and to its right.
    const c = Math.cos(est.gamma_rad);
    const s = Math.sin(est.gamma_rad);
    this.camera.position.set(est.x_m - 1.6 * c + 0.9 * s, est.y_m - 1.6 * s - 0.9 * c, 1.0);
    this.camera.lookAt(est.x_m, est.y_m, 0.35);
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

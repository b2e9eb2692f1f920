// Orbit and fly cameras for mouse, keyboard and touch. Orbit: drag rotates
// around the target, wheel / pinch zooms, right-drag or shift-drag pans.
// Fly (F toggles): drag looks around, WASD moves, Q/E down/up, shift faster.
import { vec3 } from './math.js';

export class CameraControls {
  constructor(element, camera, sceneRadius) {
    this.el = element;
    this.camera = camera;
    this.radius = sceneRadius;
    this.mode = 'orbit';
    this.keys = new Set();
    this.moved = true;
    const f = vec3.normalize(camera.forward);
    this.yaw = Math.atan2(f[0], -f[2]);
    this.pitch = Math.asin(Math.max(-1, Math.min(1, f[1])));
    this.distance = Math.max(sceneRadius * 1.5, 1e-6);
    this.target = vec3.add(camera.position, vec3.scale(f, this.distance));
    this.pointers = new Map();
    element.addEventListener('pointerdown', (e) => { element.setPointerCapture(e.pointerId); this.pointers.set(e.pointerId, e); });
    element.addEventListener('pointerup', (e) => this.pointers.delete(e.pointerId));
    element.addEventListener('pointercancel', (e) => this.pointers.delete(e.pointerId));
    element.addEventListener('pointermove', (e) => this.onMove(e));
    element.addEventListener('wheel', (e) => { e.preventDefault(); this.zoom(Math.exp(e.deltaY * 0.001)); }, { passive: false });
    element.addEventListener('contextmenu', (e) => e.preventDefault());
    addEventListener('keydown', (e) => {
      if (e.target instanceof HTMLInputElement) return;
      if (e.code === 'KeyF') this.setMode(this.mode === 'orbit' ? 'fly' : 'orbit');
      this.keys.add(e.code);
    });
    addEventListener('keyup', (e) => this.keys.delete(e.code));
    addEventListener('blur', () => this.keys.clear());
  }

  setMode(mode) {
    this.mode = mode;
    if (mode === 'orbit') this.target = vec3.add(this.camera.position, vec3.scale(this.forward(), this.distance));
  }

  forward() {
    const cp = Math.cos(this.pitch);
    return [Math.sin(this.yaw) * cp, Math.sin(this.pitch), -Math.cos(this.yaw) * cp];
  }

  zoom(factor) {
    this.distance = Math.min(Math.max(this.distance * factor, this.radius * 0.01), this.radius * 20);
    this.moved = true;
  }

  onMove(e) {
    const prev = this.pointers.get(e.pointerId);
    if (!prev) return;
    const dx = e.clientX - prev.clientX, dy = e.clientY - prev.clientY;
    if (this.pointers.size === 2) {   // pinch
      const [a, b] = [...this.pointers.values()];
      const before = Math.hypot(a.clientX - b.clientX, a.clientY - b.clientY);
      this.pointers.set(e.pointerId, e);
      const [c, d] = [...this.pointers.values()];
      const after = Math.hypot(c.clientX - d.clientX, c.clientY - d.clientY);
      if (before > 0 && after > 0) this.zoom(before / after);
      return;
    }
    this.pointers.set(e.pointerId, e);
    const pan = e.buttons === 2 || e.shiftKey;
    if (pan && this.mode === 'orbit') {
      const f = this.forward(), r = vec3.normalize(vec3.cross(f, [0, 1, 0])), u = vec3.cross(r, f);
      const s = this.distance * 0.002;
      this.target = vec3.add(this.target, vec3.add(vec3.scale(r, -dx * s), vec3.scale(u, dy * s)));
    } else {
      this.yaw += dx * 0.005;
      this.pitch = Math.max(-1.5, Math.min(1.5, this.pitch - dy * 0.005));
    }
    this.moved = true;
  }

  // Advances by dt seconds; returns true when the camera changed.
  update(dt) {
    const f = this.forward();
    if (this.mode === 'fly') {
      const r = vec3.normalize(vec3.cross(f, [0, 1, 0]));
      const speed = this.radius * 0.5 * dt * (this.keys.has('ShiftLeft') || this.keys.has('ShiftRight') ? 4 : 1);
      let step = [0, 0, 0];
      if (this.keys.has('KeyW')) step = vec3.add(step, f);
      if (this.keys.has('KeyS')) step = vec3.sub(step, f);
      if (this.keys.has('KeyD')) step = vec3.add(step, r);
      if (this.keys.has('KeyA')) step = vec3.sub(step, r);
      if (this.keys.has('KeyE')) step = vec3.add(step, [0, 1, 0]);
      if (this.keys.has('KeyQ')) step = vec3.sub(step, [0, 1, 0]);
      if (vec3.length(step) > 0) {
        this.camera.position = vec3.add(this.camera.position, vec3.scale(vec3.normalize(step), speed));
        this.moved = true;
      }
    } else {
      this.camera.position = vec3.sub(this.target, vec3.scale(f, this.distance));
    }
    this.camera.forward = f;
    this.camera.up = vec3.normalize(vec3.cross(vec3.cross(f, [0, 1, 0]), f));
    const moved = this.moved;
    this.moved = false;
    return moved;
  }
}

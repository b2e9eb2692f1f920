// The server's punctual lights (the protocol's `lights` list, KHR_lights_punctual
// units: directional in lux, point and spot in candela) as three.js lights,
// which use the same physical units since r155. three.js's own falloff (a
// squared range window, 1/d^2 clamped below d = 0.1, a smoothstep spot cone)
// differs from glTF's: material-patch.js replaces it in patched materials.
import { DirectionalLight, Group, PointLight, SpotLight, Vector3 } from 'three';

const v3 = (a) => new Vector3(a[0], a[1], a[2]);

export class ServerLights {
  constructor({ shadowMapSize = 1024 } = {}) {
    this.group = new Group();
    this.group.name = 'lightcast lights';
    this.shadowMapSize = shadowMapSize;
    this.centre = new Vector3();
    this.radius = 1;
    this.list = [];
  }

  // The scene's bounding sphere: shadow cameras are fitted to it as the
  // native renderer fits its shadow maps (engine/shadow_maps.cpp).
  setBounds(centre, radius) {
    this.centre.copy(centre);
    this.radius = Math.max(radius, 1e-6);
    this.set(this.list);
  }

  set(list) {
    this.list = list;
    for (const light of [...this.group.children]) {
      this.group.remove(light);
      if (light.target) this.group.remove(light.target);
      light.dispose?.();
    }
    for (const l of list) {
      const light = this.make(l);
      if (light) this.group.add(light);
    }
  }

  make(l) {
    const colour = l.color ?? [1, 1, 1];
    const r = this.radius, c = this.centre, res = this.shadowMapSize;
    const dir = v3(l.direction ?? [0, -1, 0]).normalize();
    let light;
    if (l.kind === 'directional') {
      light = new DirectionalLight(0xffffff, l.intensity);
      light.position.copy(c).addScaledVector(dir, -2 * r);
      light.target.position.copy(c);
      const cam = light.shadow.camera;
      Object.assign(cam, { left: -r, right: r, bottom: -r, top: r, near: 0.5 * r, far: 3.5 * r });
      light.shadow.normalBias = (2.5 * 2 * r) / res;
    } else if (l.kind === 'spot') {
      const outer = ((l.outer_cone_deg ?? 45) * Math.PI) / 180, inner = ((l.inner_cone_deg ?? 0) * Math.PI) / 180;
      light = new SpotLight(0xffffff, l.intensity, l.range || 0, outer, 1 - inner / Math.max(outer, 1e-6), 2);
      light.position.copy(v3(l.position));
      light.target.position.copy(v3(l.position)).add(dir);
      const far = light.position.distanceTo(c) + r;
      Object.assign(light.shadow.camera, { near: far * 1e-3, far });
      // lightcast offsets by 1.5-3.5 shadow texels at the receiver's distance;
      // three.js takes one world distance: 2.5 texels at the scene's centre.
      light.shadow.normalBias = (2.5 * 2 * Math.tan(Math.min(outer, 1.48)) * light.position.distanceTo(c)) / res;
    } else if (l.kind === 'point') {
      light = new PointLight(0xffffff, l.intensity, l.range || 0, 2);
      light.position.copy(v3(l.position));
      const far = light.position.distanceTo(c) + r;
      Object.assign(light.shadow.camera, { near: far * 1e-3, far });
      light.shadow.normalBias = (2.5 * 2 * light.position.distanceTo(c)) / res;   // cube faces: 90 degrees
    } else {
      return null;
    }
    light.color.setRGB(colour[0], colour[1], colour[2]);   // linear RGB, as in glTF
    light.castShadow = true;
    light.shadow.mapSize.set(res, res);
    // No depth bias: perspective depth is too uneven for a constant one
    // (it hid whole shadows); the normal offset above keeps acne away.
    light.shadow.bias = 0;
    light.shadow.camera.updateProjectionMatrix();
    if (light.target) this.group.add(light.target);
    light.userData.lightcast = l;
    return light;
  }
}

// The three.js lights under `root` (e.g. GLTFLoader's KHR_lights_punctual
// lights) as a protocol light list, removed from the scene: ServerLights can
// then fit and shadow them as it does the server's (static lightmaps).
export function lightsFromObjects(root) {
  const found = [];
  root.updateMatrixWorld(true);
  root.traverse((o) => { if (o.isLight) found.push(o); });
  const list = [];
  for (const o of found) {
    const position = o.getWorldPosition(new Vector3());
    const l = { position: position.toArray(), color: [o.color.r, o.color.g, o.color.b], intensity: o.intensity,
                range: o.distance || 0, direction: [0, -1, 0], inner_cone_deg: 0, outer_cone_deg: 45 };
    if (o.isDirectionalLight || o.isSpotLight) {
      const target = o.target.getWorldPosition(new Vector3());
      l.direction = target.sub(position).normalize().toArray();
    }
    if (o.isDirectionalLight) l.kind = 'directional';
    else if (o.isSpotLight) {
      l.kind = 'spot';
      l.outer_cone_deg = (o.angle * 180) / Math.PI;
      l.inner_cone_deg = l.outer_cone_deg * (1 - o.penumbra);
    } else if (o.isPointLight) l.kind = 'point';
    else continue;
    list.push(l);
    o.parent?.remove(o);
  }
  return list;
}

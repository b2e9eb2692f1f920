// lightcast-three: streamed lightcast GI for three.js apps (docs/three.md).
export { LightcastGI, applyStaticLightmap, serverRoot } from './lightcast-gi.js';
export { patchMaterial, SHARED_GLSL, SOURCE_LINEAR, SOURCE_STREAM } from './material-patch.js';
export { ServerLights, lightsFromObjects } from './server-lights.js';
export { LightmapStream } from './stream.js';

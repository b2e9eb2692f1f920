// Makes a three.js MeshStandardMaterial (or MeshPhysicalMaterial) add
// lightcast's indirect light exactly as the native renderer does
// (shaders/common/indirect.glsl, fetched from the server): diffuse colour x RGB
// + Fresnel(n.v) x A, with A evaluated for this eye in the directional_l1
// layout. The light map on TEXCOORD_1 (`lightMap.channel = 1`) is either the
// decoded video frame (toned, packed RGB | A, docs/protocol.md section 5) or a
// linear RGBA texture (a static export: RGB = irradiance / pi, A = specular).
// three.js's own use of the light map (irradiance with its energy
// compensation) is taken out, so the two paths cannot both add light.
import { ShaderChunk } from 'three';

export const SOURCE_STREAM = 0;   // the decoded lightcast video frame
export const SOURCE_LINEAR = 1;   // a linear float RGBA lightmap (lightmap.exr)

// Our functions go before main(); the shared GLSL needs only sampler2D and
// the usual built-ins, and every name it defines starts with lc_ / LC_.
function prelude(sharedGlsl) {
  return `uniform vec2 lc_tone;
uniform float lc_lightmap_size;
uniform bool lc_directional;
uniform int lc_source;
${sharedGlsl}
vec3 lc_world_direction(vec3 view_dir) { return normalize((vec4(view_dir, 0.0) * viewMatrix).xyz); }
`;
}

const INDIRECT = `
#ifdef USE_LIGHTMAP
	{
		vec3 lcN = normal;             // view space, flipped for back faces
		vec3 lcV = geometryViewDir;
		vec4 lcGi;
		if (lc_source == ${SOURCE_LINEAR}) {
			lcGi = texture2D(lightMap, vLightMapUv);
		} else if (lc_directional) {
			vec3 lcU;
			lcGi = lc_sample_stream_directional(lightMap, vLightMapUv, lc_lightmap_size, lc_tone.x, lc_tone.y, lcU);
			lcGi.a = lc_specular_directional(lcGi.a, lcU, lc_world_direction(lcN), lc_world_direction(lcV), roughnessFactor);
		} else {
			lcGi = lc_sample_stream(lightMap, vLightMapUv, lc_lightmap_size, lc_tone.x, lc_tone.y);
		}
		lcGi *= lightMapIntensity;
		reflectedLight.indirectDiffuse += lc_diffuse_color(diffuseColor.rgb, metalnessFactor) * lcGi.rgb;
		reflectedLight.indirectSpecular += lc_fresnel_schlick(lc_specular_f0(diffuseColor.rgb, metalnessFactor),
		                                                      max(dot(lcN, lcV), 0.0)) * lcGi.a;
	}
#endif
`;

// three.js's light-map block without the light map (its IBL parts stay).
function mapsChunkWithoutLightMap() {
  const chunk = ShaderChunk.lights_fragment_maps;
  const stripped = chunk.replace(/#ifdef USE_LIGHTMAP[\s\S]*?#endif/, '');
  if (stripped === chunk) throw new Error('lightcast-three: this three.js has no light-map block in lights_fragment_maps; unsupported version');
  return stripped;
}

// three.js's punctual-light falloff as KHR_lights_punctual (and lightcast)
// define it: 1/d^2 windowed by (1 - (d/range)^4) clamped, not squared and not
// clamped at d = 0.1; the spot cone a squared linear ramp from the outer to the
// inner cone, not a smoothstep. Without this a spot light's cone edge is up
// to twice as bright as the server's.
const GLTF_FALLOFF = `float getDistanceAttenuation( const in float lightDistance, const in float cutoffDistance, const in float decayExponent ) {
	float distanceFalloff = 1.0 / max( pow( lightDistance, decayExponent ), 1e-12 );
	if ( cutoffDistance > 0.0 ) distanceFalloff *= saturate( 1.0 - pow4( lightDistance / cutoffDistance ) );
	return distanceFalloff;
}

float getSpotAttenuation( const in float coneCosine, const in float penumbraCosine, const in float angleCosine ) {
	float t = saturate( ( angleCosine - coneCosine ) / max( penumbraCosine - coneCosine, 1e-3 ) );
	return t * t;
}
`;

function lightsChunkWithGltfFalloff() {
  const chunk = ShaderChunk.lights_pars_begin;
  const fn = (name) => new RegExp(`float ${name}\\([^)]*\\) \\{[\\s\\S]*?\\n\\}\\n`);
  const a = chunk.match(fn('getDistanceAttenuation')), b = chunk.match(fn('getSpotAttenuation'));
  if (!a || !b) throw new Error('lightcast-three: this three.js has no getDistanceAttenuation/getSpotAttenuation in lights_pars_begin; unsupported version');
  return chunk.replace(a[0], '').replace(b[0], GLTF_FALLOFF);
}

// Patches `material` in place. `uniforms`: shared objects {lc_tone,
// lc_lightmap_size, lc_directional, lc_source} whose .value the caller
// updates; `sharedGlsl`: the expanded text of the shared include files.
export function patchMaterial(material, uniforms, sharedGlsl) {
  if (!material.isMeshStandardMaterial) return false;
  if (material.userData.lightcast) return true;
  material.userData.lightcast = true;
  const previous = material.onBeforeCompile;
  material.onBeforeCompile = (shader, renderer) => {
    previous?.call(material, shader, renderer);
    Object.assign(shader.uniforms, uniforms);
    let fs = shader.fragmentShader;
    const need = ['#include <lights_pars_begin>', '#include <lights_fragment_maps>', '#include <lights_fragment_end>', 'void main() {'];
    for (const n of need)
      if (!fs.includes(n)) throw new Error(`lightcast-three: the material's fragment shader lacks "${n}"`);
    fs = fs.replace('void main() {', `${prelude(sharedGlsl)}\nvoid main() {`);
    fs = fs.replace('#include <lights_pars_begin>', lightsChunkWithGltfFalloff());
    fs = fs.replace('#include <lights_fragment_maps>', mapsChunkWithoutLightMap());
    fs = fs.replace('#include <lights_fragment_end>', `#include <lights_fragment_end>\n${INDIRECT}`);
    shader.fragmentShader = fs;
  };
  const previousKey = material.customProgramCacheKey?.bind(material);
  material.customProgramCacheKey = () => `lightcast-2|${previousKey ? previousKey() : ''}`;
  material.needsUpdate = true;
  return true;
}

// The include files every client's indirect light needs, in order.
export const SHARED_GLSL = ['common/brdf.glsl', 'common/indirect.glsl', 'common/lightmap_stream.glsl'];

// window.renderCase(url, models, size, lights): the glTF at url drawn by three.js from its
// first camera, lit by `lights` only (no environment, no ambient), into a float target of
// size x size with no tone mapping, once per model; returns {model: the linear RGBA, rows
// top first, alpha the mesh's coverage, as base64 of float32}.
//
// model "stock": three.js as it ships. model "extension": three.js brought to the
// model of KHR_materials_anisotropy (its README's sample implementation) by replacing
// four lines of its shader chunks before compiling:
//   - no multiple-scattering energy compensation on direct light (lights_fragment_begin
//     scales the direct specular by 1 + F0 (1 / E_ss - 1));
//   - the visibility clamped to [0, 1] as the extension's V_GGX_anisotropic does
//     (lights_physical_pars_fragment returns 0.5 / (gv + gl) unclamped);
//   - no roughness added from the screen derivatives of the geometric normal
//     (lights_physical_fragment's geometryRoughness);
//   - Schlick's Fresnel with the fifth power as glTF defines it (common's F_Schlick has
//     Epic's exp2 fit of it).
// three.js's roughness floor of 0.045 stays: the files of the test are rougher. Its
// horizon stays too: ñ·l, ñ·v and ñ·h saturated to [0, 1] are the sample implementation's
// clampedDot, which gltf-aniso takes (MATH.md section 11).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const edits = {
  common: [
    'float fresnel = exp2( ( - 5.55473 * dotVH - 6.98316 ) * dotVH );',
    'float fresnel = pow( 1.0 - dotVH, 5.0 );', 2],  // vec3 and float F_Schlick
  lights_fragment_begin: [
    'material.multiScatteringCompensation = 1.0 + material.specularColorBlended * ( 1.0 / EssMs - 1.0 );',
    'material.multiScatteringCompensation = vec3( 1.0 );', 1],
  lights_physical_pars_fragment: [
    'return 0.5 / max( gv + gl, EPSILON );',
    'return saturate( 0.5 / max( gv + gl, EPSILON ) );', 2],  // isotropic and anisotropic V
  lights_physical_fragment: ['material.roughness += geometryRoughness;', '', 1],
};

// The chunks with the edits, each checked to match where three.js has it, so that a
// three.js whose chunks changed fails here instead of rendering its stock model.
const chunks = {};
for (const [name, [from, to, count]] of Object.entries(edits)) {
  const text = THREE.ShaderChunk[name];
  const found = text.split(from).length - 1;
  if (found !== count)
    throw new Error(`three.js ${THREE.REVISION}: ${name} has "${from}" ${found} times, expected ${count}`);
  chunks[name] = text.replaceAll(from, to);
}

function extensionModel(shader) {
  for (const [name, text] of Object.entries(chunks)) {
    const include = `#include <${name}>`;
    if (!shader.fragmentShader.includes(include))
      throw new Error(`three.js ${THREE.REVISION}: the fragment shader has no ${include}`);
    shader.fragmentShader = shader.fragmentShader.replace(include, text);
  }
}

const renderer = new THREE.WebGLRenderer({ antialias: false });
renderer.toneMapping = THREE.NoToneMapping;
renderer.setClearColor(0x000000, 0);

// The target's pixels as base64 of float32 RGBA, rows top first (GL's row 0 is the bottom).
function readBack(target, size) {
  const gl = new Float32Array(size * size * 4);
  renderer.readRenderTargetPixels(target, 0, 0, size, size, gl);
  const top = new Float32Array(gl.length);
  for (let y = 0; y < size; ++y)
    top.set(gl.subarray((size - 1 - y) * size * 4, (size - y) * size * 4), y * size * 4);
  const bytes = new Uint8Array(top.buffer);
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

window.renderCase = async (url, models, size, lights) => {
  for (const model of models)
    if (model !== 'stock' && model !== 'extension') throw new Error(`model ${model}: stock or extension`);
  const gltf = await new GLTFLoader().loadAsync(url);
  const scene = gltf.scene;
  const materials = [];
  scene.traverse((o) => { if (o.isMesh) materials.push(o.material); });
  if (materials.length === 0) throw new Error(`${url}: no mesh`);
  for (const m of materials) {
    // What the test compares: the exported maps and the extension, as three.js reads them;
    // a file whose engine fit left the extension out (MATH.md section 17.4) is core glTF's
    // isotropic GGX (a MeshStandardMaterial), with its other maps.
    const extension = m.isMeshPhysicalMaterial && m.anisotropy > 0;
    if ((extension && !m.anisotropyMap) || !m.normalMap || !m.roughnessMap || !m.metalnessMap)
      throw new Error(`${url}: the material lacks one of its maps`);
  }
  for (const l of lights) {
    const color = new THREE.Color(l.color[0], l.color[1], l.color[2]);
    // Intensity 1 and the colour: a directional light's irradiance, a point light's at
    // distance 1 with the inverse-square falloff (decay 2, no cut-off distance).
    const light = l.point ? new THREE.PointLight(color, 1, 0, 2) : new THREE.DirectionalLight(color, 1);
    light.position.set(l.position[0], l.position[1], l.position[2]);
    scene.add(light);
  }
  if (gltf.cameras.length === 0) throw new Error(`${url}: no camera`);
  const camera = gltf.cameras[0];
  camera.aspect = 1;  // the square target
  camera.updateProjectionMatrix();
  scene.updateMatrixWorld(true);

  const target = new THREE.WebGLRenderTarget(size, size, { type: THREE.FloatType });
  const images = {};
  for (const model of models) {
    for (const m of materials) {
      m.onBeforeCompile = model === 'extension' ? extensionModel : () => {};
      m.customProgramCacheKey = () => model;
      m.needsUpdate = true;
    }
    renderer.setRenderTarget(target);
    renderer.clear();
    renderer.render(scene, camera);
    images[model] = readBack(target, size);
  }
  renderer.setRenderTarget(null);
  target.dispose();
  scene.traverse((o) => {
    if (!o.isMesh) return;
    o.geometry.dispose();
    for (const t of Object.values(o.material)) if (t && t.isTexture) t.dispose();
    o.material.dispose();
  });
  return images;
};

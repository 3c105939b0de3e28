// cellsat viewer: plays the animated glTF of `cellsat_plan export` next to its plan JSON
// (docs/viewer.md). One plain ES module; three.js comes from the import map in index.html.
//
// Inputs: URL parameters glb=URL and plan=URL (relative to the page), optional t=SECONDS,
// step=N (1-based, jumps to the start of step N), play=1, speed=X; or the file pickers, or
// dropping the two files on the page.
//
// The glTF contract (docs/export.md): one node per cell named `cell <id>`, arm link nodes
// `arm link 1`..`arm link 4`, one animation named `plan` whose time is plan time in
// seconds; step k starts at the sum of the durations (last `joints.t`) of steps 0..k-1.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const HIGHLIGHT = new THREE.Color(0xff8a1e);
const $ = (id) => document.getElementById(id);

const ui = {
  view: $('view'), message: $('message'), stats: $('stats').tBodies[0], steps: $('steps'),
  back: $('step-back'), play: $('play'), forward: $('step-forward'), timeline: $('timeline'),
  time: $('time'), counter: $('step-counter'), speed: $('speed'),
  pickGlb: $('pick-glb'), pickPlan: $('pick-plan'), info: $('step-info'),
};

// --- state ----------------------------------------------------------------------------
const state = {
  plan: null,        // the parsed plan JSON
  starts: [0],       // starts[k]: plan time at which step k starts; starts[n] = duration
  duration: 0,
  time: 0,
  step: -1,          // index of the current step, -1 without steps
  playing: false,
  speed: 1,
  gltf: null,
  model: null,       // the glTF scene in our scene
  mixer: null,
  action: null,
  cells: new Map(),  // cell id -> its node in the glTF scene
  lit: [],           // meshes highlighted now
  glbName: '', planName: '',
  glbSource: null, planSource: null,
};

// --- three.js scene -------------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.outputColorSpace = THREE.SRGBColorSpace;
ui.view.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x2b303a);
scene.add(new THREE.HemisphereLight(0xf2f4ff, 0x40444c, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
sun.position.set(3, 6, 4);
scene.add(sun);
const grid = new THREE.GridHelper(20, 20, 0x59606e, 0x3a404c);
scene.add(grid);

const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 1000);
camera.position.set(8, 6, 10);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;

function resize() {
  const w = Math.max(1, ui.view.clientWidth), h = Math.max(1, ui.view.clientHeight);
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
new ResizeObserver(resize).observe(ui.view);
resize();

function frameModel(object) {
  const box = new THREE.Box3().setFromObject(object);
  if (box.isEmpty()) return;
  const size = box.getSize(new THREE.Vector3());
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(size.length() / 2, 0.5);
  const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.1;
  const direction = new THREE.Vector3(1, 0.75, 1.25).normalize();
  camera.position.copy(center).addScaledVector(direction, distance);
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  const extent = Math.ceil(Math.max(size.x, size.z) + 4);
  grid.scale.setScalar(extent / 20);
  grid.position.set(center.x, box.min.y - 0.01, center.z);
}

// --- messages -------------------------------------------------------------------------
function say(text, isError = false) {
  ui.message.textContent = text;
  ui.message.classList.toggle('error', isError);
  if (isError) {
    window.viewerErrors.push(text);
    console.error(text);
  }
}
window.viewerErrors = [];

// --- the plan -------------------------------------------------------------------------
function siteText(site) {
  return site ? `${site.cell} ${site.face}` : '';
}

function stepDuration(step) {
  const t = step && step.joints && step.joints.t;
  return Array.isArray(t) && t.length ? Number(t[t.length - 1]) || 0 : 0;
}

function setPlan(plan, name) {
  if (!plan || plan.format !== 'cellsat-plan' || !Array.isArray(plan.steps)) {
    throw new Error(`${name}: not a cellsat plan (format '${plan && plan.format}')`);
  }
  state.plan = plan;
  state.planName = name;
  state.starts = [0];
  for (const step of plan.steps) state.starts.push(state.starts[state.starts.length - 1] + stepDuration(step));
  state.duration = state.starts[state.starts.length - 1];
  ui.timeline.max = String(state.duration);
  renderStats();
  renderSteps();
  renderTrack();
}

// The plan's steps as coloured segments of a strip under the slider.
function renderTrack() {
  const strip = document.getElementById('timeline-steps');
  if (!state.duration) { strip.style.background = ''; return; }
  const stops = [];
  state.plan.steps.forEach((step, k) => {
    const colour = step.op === 'crawl' ? '#5a6272' : step.op === 'carry' ? '#f0a35e' : '#e0609a';
    const a = (100 * state.starts[k] / state.duration).toFixed(3);
    const b = (100 * state.starts[k + 1] / state.duration).toFixed(3);
    stops.push(`${colour} ${a}%`, `${colour} ${b}%`);
  });
  strip.style.background = `linear-gradient(to right, ${stops.join(', ')})`;
}

function fmt(value, digits = 3) {
  if (typeof value !== 'number') return value === undefined ? '—' : String(value);
  return Number.isInteger(value) ? String(value) : value.toFixed(digits);
}

function renderStats() {
  const s = state.plan.stats || {};
  const rows = [
    ['planner', state.plan.planner || '—'],
    ['cells', fmt(s.cells)],
    ['motions', fmt(s.motions)],
    ['carries', fmt(s.carries)],
    ['crawls', fmt(s.crawls)],
    ['group carries', fmt(s.group_carries)],
    ['cells moved', fmt(s.cells_moved)],
    ['lower bound (carries)', fmt(s.lower_bound_carries)],
    ['duration', `${fmt(s.duration_s, 2)} s`],
    ['min clearance', fmt(s.min_clearance)],
  ];
  ui.stats.replaceChildren(...rows.map(([key, value], i) => {
    const tr = document.createElement('tr');
    tr.id = 'stat-' + ['planner', 'cells', 'motions', 'carries', 'crawls', 'group_carries',
      'cells_moved', 'lower_bound_carries', 'duration_s', 'min_clearance'][i];
    tr.innerHTML = '<td></td><td></td>';
    tr.cells[0].textContent = key;
    tr.cells[1].textContent = value;
    return tr;
  }));
}

function renderSteps() {
  const items = state.plan.steps.map((step, k) => {
    const li = document.createElement('li');
    li.className = 'op-' + step.op;
    li.dataset.step = String(k);
    const moved = (step.moved || []).map((m) => m.cell).join(' ');
    for (const [cls, text] of [['index', String(k + 1)], ['op', step.op], ['moved', moved || '—'],
      ['base', siteText(step.base)]]) {
      const span = document.createElement('span');
      span.className = cls;
      span.textContent = text;
      li.appendChild(span);
    }
    li.title = `step ${k + 1}: ${step.op} from ${siteText(step.from)} to ${siteText(step.to)}, ` +
      `base ${siteText(step.base)}, ${stepDuration(step).toFixed(2)} s` +
      (step.clearance !== undefined ? `, clearance ${fmt(step.clearance)}` : '');
    return li;
  });
  ui.steps.replaceChildren(...items);
}

ui.steps.addEventListener('click', (event) => {
  const li = event.target.closest('li[data-step]');
  if (li) gotoStep(Number(li.dataset.step));
});

// --- the glTF -------------------------------------------------------------------------
function setModel(gltf, name) {
  if (state.model) {
    scene.remove(state.model);
    state.mixer && state.mixer.stopAllAction();
  }
  state.gltf = gltf;
  state.glbName = name;
  // The export is +z up (the plan's world frame, docs/export.md); three.js is +y up.
  state.model = new THREE.Group();
  state.model.name = 'z-up';
  state.model.rotation.x = -Math.PI / 2;
  state.model.add(gltf.scene);
  state.cells = new Map();
  state.lit = [];
  scene.add(state.model);

  // The loader sanitises node names (`cell c01` -> `cell_c01`); read the originals from
  // the file's own node list through the loader's object -> node index associations.
  const nodes = (gltf.parser && gltf.parser.json && gltf.parser.json.nodes) || [];
  gltf.scene.traverse((object) => {
    const assoc = gltf.parser && gltf.parser.associations.get(object);
    const original = assoc && assoc.nodes !== undefined && nodes[assoc.nodes] ? nodes[assoc.nodes].name : object.name;
    const match = /^cell[ _](.+)$/.exec(original || '');
    if (match && !state.cells.has(match[1])) state.cells.set(match[1], object);
    if (object.isMesh) {
      // Own materials per mesh, so that lighting one cell does not light those sharing it.
      object.userData.baseMaterial = object.material;
      object.userData.litMaterial = null;
    }
  });

  const clips = gltf.animations || [];
  const clip = clips.find((c) => c.name === 'plan') || clips[0];
  state.mixer = new THREE.AnimationMixer(gltf.scene);
  state.action = null;
  if (clip) {
    state.action = state.mixer.clipAction(clip);
    state.action.setLoop(THREE.LoopOnce, 1);
    state.action.clampWhenFinished = true;
    state.action.play();
  } else {
    say(`${name}: no animation 'plan'; showing the still scene`, true);
  }
  state.model.updateMatrixWorld(true);
  frameModel(state.model);
}

function litMaterial(mesh) {
  if (!mesh.userData.litMaterial) {
    const paint = (material) => {
      const m = material.clone();
      if (m.emissive) {
        // Emissive light adds to the lit colour, so a bright base (the gold controllers)
        // would only get brighter: darken the base colour, let the emissive orange show.
        if (m.color) m.color.multiplyScalar(0.25);
        m.emissive.copy(HIGHLIGHT);
        m.emissiveIntensity = 1.0;
      } else if (m.color) {
        m.color.copy(HIGHLIGHT);
      }
      return m;
    };
    const base = mesh.userData.baseMaterial;
    mesh.userData.litMaterial = Array.isArray(base) ? base.map(paint) : paint(base);
  }
  return mesh.userData.litMaterial;
}

function highlight(step) {
  for (const mesh of state.lit) mesh.material = mesh.userData.baseMaterial;
  state.lit = [];
  if (!step || !state.model) return;
  for (const m of step.moved || []) {
    const node = state.cells.get(m.cell);
    if (!node) continue;
    node.traverse((object) => {
      if (object.isMesh && object.userData.baseMaterial) {
        object.material = litMaterial(object);
        state.lit.push(object);
      }
    });
  }
}

// --- time and steps -------------------------------------------------------------------
function stepAt(t) {
  const n = state.plan ? state.plan.steps.length : 0;
  if (n === 0) return -1;
  // The last step whose start is at or before t (binary search over starts[0..n-1]).
  let lo = 0, hi = n - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (state.starts[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

function seek(t) {
  t = Math.min(Math.max(Number(t) || 0, 0), state.duration);
  state.time = t;
  if (state.action) {
    const clipDuration = state.action.getClip().duration;
    state.action.enabled = true;
    state.action.paused = false;
    state.action.time = Math.min(t, clipDuration);
    state.mixer.update(0);
  }
  ui.timeline.value = String(t);
  ui.time.textContent = `${t.toFixed(2)} / ${state.duration.toFixed(2)} s`;
  const k = stepAt(t);
  const n = state.plan ? state.plan.steps.length : 0;
  ui.counter.textContent = `step ${k + 1} / ${n}`;
  ui.counter.dataset.step = String(k + 1);
  if (k !== state.step) {
    state.step = k;
    const old = ui.steps.querySelector('li.current');
    old && old.classList.remove('current');
    const li = ui.steps.children[k];
    if (li) {
      li.classList.add('current');
      li.scrollIntoView({ block: 'nearest' });
    }
    highlight(k >= 0 ? state.plan.steps[k] : null);
    ui.info.textContent = k >= 0 ? stepText(state.plan.steps[k], k) : '';
  }
}

function stepText(step, k) {
  const moved = (step.moved || []).map((m) => m.cell).join(', ');
  return `step ${k + 1}: ${step.op}${moved ? ' ' + moved : ''} — base ${siteText(step.base)}, ` +
    `end ${siteText(step.from)} → ${siteText(step.to)}, ${stepDuration(step).toFixed(2)} s`;
}

function gotoStep(k) {
  const n = state.plan ? state.plan.steps.length : 0;
  if (n === 0) return;
  k = Math.min(Math.max(k, 0), n - 1);
  setPlaying(false);
  seek(state.starts[k]);
}

function stepBack() {
  if (state.step < 0) return;
  // Back to the start of this step, or to the previous one when already at its start.
  const atStart = state.time - state.starts[state.step] < 1e-6;
  gotoStep(atStart ? state.step - 1 : state.step);
}

function stepForward() {
  if (state.step < 0) return;
  if (state.step + 1 < state.plan.steps.length) gotoStep(state.step + 1);
  else { setPlaying(false); seek(state.duration); }
}

function setPlaying(on) {
  on = Boolean(on) && state.duration > 0;
  if (on && state.time >= state.duration) seek(0);
  state.playing = on;
  ui.play.textContent = on ? 'pause' : 'play';
  ui.play.setAttribute('aria-pressed', String(on));
}

ui.play.addEventListener('click', () => setPlaying(!state.playing));
ui.back.addEventListener('click', stepBack);
ui.forward.addEventListener('click', stepForward);
ui.timeline.addEventListener('input', () => {
  setPlaying(false);
  seek(Number(ui.timeline.value));
});
ui.speed.addEventListener('change', () => { state.speed = Number(ui.speed.value) || 1; });
// Buttons clicked with the mouse do not take the focus, so that space stays play/pause
// (a focused button would also be clicked by it). Keys typed into a field stay there.
for (const button of document.querySelectorAll('footer button')) {
  button.addEventListener('mousedown', (event) => event.preventDefault());
}
window.addEventListener('keydown', (event) => {
  const target = event.target.closest ? event.target : document.body;
  if (target.closest('input, select, textarea')) return;
  if (event.key === ' ' && !target.closest('button')) { setPlaying(!state.playing); event.preventDefault(); }
  else if (event.key === 'ArrowLeft') { stepBack(); event.preventDefault(); }
  else if (event.key === 'ArrowRight') { stepForward(); event.preventDefault(); }
});

// --- the loop -------------------------------------------------------------------------
const clock = new THREE.Clock();
let frames = 0;
function tick() {
  const dt = Math.min(clock.getDelta(), 0.25);
  if (state.playing) {
    const t = state.time + dt * state.speed;
    seek(t);
    if (t >= state.duration) setPlaying(false);
  }
  renderer.render(scene, camera);
  frames += 1;
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);

function nextFrame() {
  const start = frames;
  return new Promise((resolve) => {
    const wait = () => (frames > start ? resolve() : requestAnimationFrame(wait));
    requestAnimationFrame(wait);
  });
}

// --- loading --------------------------------------------------------------------------
async function readPlan(source) {
  if (source instanceof File) return { data: JSON.parse(await source.text()), name: source.name };
  const response = await fetch(source);
  if (!response.ok) throw new Error(`${source}: HTTP ${response.status}`);
  return { data: await response.json(), name: source };
}

async function readGlb(source) {
  const loader = new GLTFLoader();
  if (source instanceof File) {
    return { gltf: await loader.parseAsync(await source.arrayBuffer(), ''), name: source.name };
  }
  return { gltf: await loader.loadAsync(source), name: source };
}

// Loads what is given (either or both), then shows time t or the start of step `step`.
// The two loads are independent: a plan that loads is shown even when its glTF does not.
async function load({ glb, plan, t, step } = {}) {
  document.body.dataset.ready = '0';
  const started = performance.now();
  const errors = [];
  if (plan) {
    try {
      say('loading the plan…');
      const { data, name } = await readPlan(plan);
      setPlan(data, name);
      state.planSource = plan;
    } catch (error) {
      errors.push(`cannot load the plan: ${error.message || error}`);
    }
  }
  if (glb) {
    try {
      say('loading the glTF…');
      const { gltf, name } = await readGlb(glb);
      setModel(gltf, name);
      state.glbSource = glb;
    } catch (error) {
      errors.push(`cannot load the glTF: ${error.message || error}`);
    }
  }
  if (!state.plan && state.gltf) {
    // No plan JSON: the export's extras.cellsat (docs/export.md) still hold the steps.
    const extras = state.gltf.userData && state.gltf.userData.cellsat;
    if (extras && Array.isArray(extras.steps)) {
      setPlan(planFromExtras(extras), `${state.glbName} (steps from the glTF; no plan stats)`);
    }
  }
  if (!state.plan && state.action) {
    // Neither a plan nor steps in the file: the animation can still be scrubbed.
    state.duration = state.action.getClip().duration;
    ui.timeline.max = String(state.duration);
  }
  state.step = -2; // force the list, counter and highlight to refresh
  if (step !== undefined && step !== null && !Number.isNaN(step)) gotoStep(step);
  else seek(t || 0);
  await nextFrame();
  window.viewerLoadMs = performance.now() - started;
  if (errors.length) {
    say(errors.join('; '), true);
  } else {
    const parts = [state.glbName, state.planName].filter(Boolean);
    const missing = !state.plan ? 'no plan loaded yet' : !state.model ? 'no glTF loaded yet' : '';
    say(missing || `${parts.join(' + ')} (${Math.round(window.viewerLoadMs)} ms)`);
  }
  document.body.dataset.ready = '1';
}

// A plan-shaped object from the export's extras.cellsat: ops, sites, moved cells and step
// times, but no joint rows and none of the plan's stats but the duration.
function planFromExtras(extras) {
  const steps = extras.steps.map((step) => ({
    op: step.op, base: step.base, from: step.from, to: step.to,
    moved: (step.moved || []).map((m) => (typeof m === 'string' ? { cell: m } : m)),
    joints: { t: [0, Number(step.duration_s) || 0] },
  }));
  return { format: 'cellsat-plan', planner: extras.planner, steps,
    stats: { motions: steps.length, duration_s: extras.duration_s } };
}

function filesFrom(list) {
  const out = {};
  for (const file of list) {
    if (/\.(glb|gltf)$/i.test(file.name)) out.glb = file;
    else if (/\.json$/i.test(file.name)) out.plan = file;
  }
  return out;
}

ui.pickGlb.addEventListener('change', () => ui.pickGlb.files[0] && load({ glb: ui.pickGlb.files[0], t: state.time }));
ui.pickPlan.addEventListener('change', () => ui.pickPlan.files[0] && load({ plan: ui.pickPlan.files[0], t: 0 }));
window.addEventListener('dragover', (event) => { event.preventDefault(); document.body.classList.add('dragging'); });
window.addEventListener('dragleave', (event) => {
  if (!event.relatedTarget) document.body.classList.remove('dragging');
});
window.addEventListener('drop', (event) => {
  event.preventDefault();
  document.body.classList.remove('dragging');
  const files = filesFrom(event.dataTransfer.files);
  if (files.glb || files.plan) load({ ...files, t: files.plan ? 0 : state.time });
  else say('drop a .glb and/or a plan .json', true);
});

// For tests and the console: window.viewer.seek(t), .gotoStep(k) (0-based), .state.
window.viewer = { state, seek, gotoStep, stepBack, stepForward, setPlaying, load, nextFrame };

const params = new URLSearchParams(location.search);
const speed = Number(params.get('speed'));
if (speed > 0) {
  state.speed = speed;
  const option = [...ui.speed.options].find((o) => Number(o.value) === speed);
  if (option) ui.speed.value = option.value;
}
const initial = {
  glb: params.get('glb') || undefined,
  plan: params.get('plan') || undefined,
  t: params.has('t') ? Number(params.get('t')) : 0,
  step: params.has('step') ? Number(params.get('step')) - 1 : undefined,
};
if (initial.glb || initial.plan) {
  load(initial).then(() => { if (params.get('play') === '1') setPlaying(true); });
} else {
  say('open a .glb and its plan .json (file pickers, drag and drop, or ?glb=…&plan=…)');
  document.body.dataset.ready = '1';
}

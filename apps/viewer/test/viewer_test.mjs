// Browser test of the viewer (docs/viewer.md), run by scripts/viewer_test.sh:
//
//   node viewer_test.mjs --viewer BUILD/viewer --glb PLAN.glb --plan PLAN.json
//                        [--screenshot OUT.png] [--chromium /usr/bin/chromium] [--timeout-ms N]
//
// Serves the built viewer and the two files from a local HTTP server on a free port, opens
// the page in headless Chromium (puppeteer-core; every request that is not to that server
// is refused, so the page must work offline), waits until it has loaded, then: scrubs the
// timeline to the middle step and checks the step counter, clicks a carry in the step list
// and checks its cells are highlighted and move during the step, steps forward and back,
// takes a screenshot and checks the canvas is not blank (not all one colour). Prints the
// measured load time; exits 1 on a failed check, 2 on bad arguments.
import { createServer } from 'node:http';
import { readFile, writeFile, stat } from 'node:fs/promises';
import { basename, extname, join, normalize, resolve } from 'node:path';
import puppeteer from 'puppeteer-core';

const args = { chromium: '/usr/bin/chromium', 'timeout-ms': '60000', screenshot: '' };
for (let i = 2; i < process.argv.length; i += 2) {
  const key = process.argv[i].replace(/^--/, '');
  if (!(key in args) && !['viewer', 'glb', 'plan'].includes(key)) usage(`unknown argument ${process.argv[i]}`);
  if (process.argv[i + 1] === undefined) usage(`${process.argv[i]} needs a value`);
  args[key] = process.argv[i + 1];
}
if (!args.viewer || !args.glb || !args.plan) usage('--viewer, --glb and --plan are required');
function usage(message) {
  console.error(`viewer_test: ${message}\nusage: node viewer_test.mjs --viewer DIR --glb FILE --plan FILE [--screenshot PNG] [--chromium PATH] [--timeout-ms N]`);
  process.exit(2);
}
const timeout = Number(args['timeout-ms']);

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
  return ok;
}

// --- a static server: the viewer at /, the two files at /data/ -----------------------
const types = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.json': 'application/json', '.glb': 'model/gltf-binary', '.png': 'image/png' };
const viewerRoot = resolve(args.viewer);
const data = { [basename(args.glb)]: resolve(args.glb), [basename(args.plan)]: resolve(args.plan) };
const server = createServer(async (req, res) => {
  const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  let file;
  if (path.startsWith('/data/')) file = data[path.slice(6)];
  else {
    const rel = normalize(path === '/' ? '/index.html' : path);
    if (!rel.includes('..')) file = join(viewerRoot, rel);
  }
  try {
    if (!file || !(await stat(file)).isFile()) throw new Error('not found');
    res.writeHead(200, { 'content-type': types[extname(file)] || 'application/octet-stream' });
    res.end(await readFile(file));
  } catch {
    res.writeHead(404);
    res.end('not found');
  }
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const origin = `http://127.0.0.1:${server.address().port}`;

const plan = JSON.parse(await readFile(args.plan, 'utf8'));
const n = plan.steps.length;
if (n === 0) usage(`${args.plan} has no steps`);
const starts = [0];
for (const s of plan.steps) starts.push(starts[starts.length - 1] + s.joints.t[s.joints.t.length - 1]);
const middle = Math.ceil(n / 2); // 1-based, as the counter shows it

const chromiumArgs = ['--headless=new', '--no-first-run', '--no-default-browser-check',
  '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist',
  '--window-size=1280,800', '--disable-dev-shm-usage'];
if (process.getuid && process.getuid() === 0) chromiumArgs.push('--no-sandbox');
const browser = await puppeteer.launch({ executablePath: args.chromium, args: chromiumArgs, headless: true, protocolTimeout: timeout });
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  const pageErrors = [], offsite = [], failed = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  page.on('requestfailed', (r) => { if (r.url().startsWith(origin)) failed.push(r.url()); });
  page.on('response', (r) => { if (r.status() >= 400) failed.push(`${r.status()} ${r.url()}`); });
  await page.setRequestInterception(true);
  page.on('request', (r) => {
    if (r.url().startsWith(origin) || r.url().startsWith('data:') || r.url().startsWith('blob:')) r.continue();
    else { offsite.push(r.url()); r.abort(); }
  });

  const url = `${origin}/index.html?glb=data/${encodeURIComponent(basename(args.glb))}&plan=data/${encodeURIComponent(basename(args.plan))}`;
  const started = Date.now();
  await page.goto(url, { waitUntil: 'load', timeout });
  await page.waitForFunction(() => document.body.dataset.ready === '1', { timeout });
  const loadMs = Date.now() - started;
  const inPageMs = await page.evaluate(() => window.viewerLoadMs);
  console.log(`load: ${loadMs} ms to ready (page load + ${Math.round(inPageMs)} ms reading the plan and the glTF)`);

  const info = await page.evaluate(() => ({
    errors: window.viewerErrors, steps: document.querySelectorAll('#steps li').length,
    counter: document.getElementById('step-counter').textContent,
    cells: window.viewer.state.cells.size, hasAction: Boolean(window.viewer.state.action),
    clip: window.viewer.state.action ? window.viewer.state.action.getClip().duration : 0,
    lb: document.querySelector('#stat-lower_bound_carries td:last-child').textContent,
    motions: document.querySelector('#stat-motions td:last-child').textContent,
  }));
  check(info.errors.length === 0, `no viewer errors ${JSON.stringify(info.errors)}`);
  check(info.steps === n, `step list has ${n} rows (${info.steps})`);
  check(info.counter === `step 1 / ${n}`, `counter at load is 'step 1 / ${n}' ('${info.counter}')`);
  check(info.cells === plan.stats.cells, `glTF has a 'cell <id>' node for each of the ${plan.stats.cells} cells (${info.cells})`);
  check(info.hasAction && Math.abs(info.clip - plan.stats.duration_s) < 0.05,
    `animation 'plan' lasts the plan's duration_s ${plan.stats.duration_s.toFixed(2)} s (${info.clip.toFixed(2)} s)`);
  check(info.lb === String(plan.stats.lower_bound_carries) && info.motions === String(plan.stats.motions),
    `stats panel shows motions ${info.motions} and lower bound ${info.lb}`);

  // Scrub the timeline slider into the middle step, as a user dragging it would.
  const tMid = (starts[middle - 1] + starts[middle]) / 2;
  await page.evaluate((t) => {
    const slider = document.getElementById('timeline');
    slider.value = String(t);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, tMid);
  await page.evaluate(() => window.viewer.nextFrame());
  const counter = await page.$eval('#step-counter', (e) => e.textContent);
  check(counter === `step ${middle} / ${n}`, `scrubbed to ${tMid.toFixed(2)} s: counter '${counter}' is 'step ${middle} / ${n}'`);
  const current = await page.$eval('#steps li.current', (e) => Number(e.dataset.step) + 1).catch(() => 0);
  check(current === middle, `step list marks step ${middle} (${current})`);

  // Screenshot of the middle step; the canvas must not be one colour.
  if (args.screenshot) {
    await page.screenshot({ path: args.screenshot });
    console.log(`screenshot: ${args.screenshot}`);
  }
  const pixels = await page.evaluate(() => {
    const gl = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = gl.width; c.height = gl.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(gl, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const counts = new Map();
    for (let i = 0; i < d.length; i += 4) {
      const key = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
      counts.set(key, (counts.get(key) || 0) + 1);
    }
    const top = Math.max(...counts.values());
    return { width: c.width, height: c.height, colours: counts.size, topShare: top / (d.length / 4) };
  });
  check(pixels.colours > 32 && pixels.topShare < 0.9,
    `canvas ${pixels.width}x${pixels.height} is not blank: ${pixels.colours} colours, the commonest ${(100 * pixels.topShare).toFixed(1)}%`);

  // A carry: clicking it in the list jumps to its start, its cells are lit and move.
  const carry = plan.steps.findIndex((s, k) => k >= middle - 1 && s.moved && s.moved.length) >= 0
    ? plan.steps.findIndex((s, k) => k >= middle - 1 && s.moved && s.moved.length)
    : plan.steps.findIndex((s) => s.moved && s.moved.length);
  if (check(carry >= 0, `the plan has a carry (step ${carry + 1})`)) {
    const cell = plan.steps[carry].moved[0].cell;
    await page.click(`#steps li[data-step="${carry}"]`);
    const before = await page.evaluate((id) => {
      const v = window.viewer;
      const node = v.state.cells.get(id);
      return { t: v.state.time, lit: v.state.lit.length, counter: document.getElementById('step-counter').textContent,
        at: node ? node.getWorldPosition(new node.position.constructor()).toArray() : null };
    }, cell);
    check(Math.abs(before.t - starts[carry]) < 1e-9 && before.counter === `step ${carry + 1} / ${n}`,
      `clicking step ${carry + 1} in the list jumps to its start ${starts[carry].toFixed(2)} s ('${before.counter}')`);
    check(before.lit > 0, `the moving cell ${cell} is highlighted (${before.lit} meshes)`);
    await page.click('#step-forward');
    const after = await page.evaluate((id) => {
      const v = window.viewer;
      const node = v.state.cells.get(id);
      return { t: v.state.time, counter: document.getElementById('step-counter').textContent,
        at: node ? node.getWorldPosition(new node.position.constructor()).toArray() : null };
    }, cell);
    const moved = before.at && after.at ? Math.hypot(...after.at.map((x, i) => x - before.at[i])) : 0;
    check(moved > 0.5, `cell ${cell} moves during step ${carry + 1} (by ${moved.toFixed(2)})`);
    check(after.counter === `step ${Math.min(carry + 2, n)} / ${n}`, `step forward: '${after.counter}'`);
    await page.click('#step-back');
    const back = await page.$eval('#step-counter', (e) => e.textContent);
    check(back === `step ${carry + 1} / ${n}`, `step back: '${back}'`);
  }

  // Play advances time.
  await page.click('#play');
  await new Promise((ok) => setTimeout(ok, 500));
  const played = await page.evaluate(() => { const t = window.viewer.state.time; window.viewer.setPlaying(false); return t; });
  check(played > starts[carry >= 0 ? carry : 0], `play advances the time (${played.toFixed(2)} s)`);

  // Keys: space plays and pauses (also after clicking a button), arrows step.
  await page.click('#step-back');
  const keyed = [];
  for (const key of ['Space', 'Space', 'ArrowRight', 'ArrowRight', 'ArrowLeft']) {
    await page.keyboard.press(key);
    keyed.push(await page.evaluate(() => `${window.viewer.state.playing ? 'playing' : 'paused'} ${window.viewer.state.step + 1}`));
  }
  const k0 = Number(keyed[1].split(' ')[1]);
  check(keyed[0].startsWith('playing') && keyed[1].startsWith('paused') &&
    keyed[2] === `paused ${Math.min(k0 + 1, n)}` && keyed[3] === `paused ${Math.min(k0 + 2, n)}` && keyed[4] === `paused ${Math.min(k0 + 1, n)}`,
  `keys space, space, right, right, left: ${keyed.join(', ')}`);

  // The file pickers load the same two files again (as a user without URL parameters would).
  const pickPlan = await page.$('#pick-plan'), pickGlb = await page.$('#pick-glb');
  await pickPlan.uploadFile(resolve(args.plan));
  await page.waitForFunction((name) => document.body.dataset.ready === '1' && (window.viewer.state.planName === name || window.viewerErrors.length > 0), { timeout }, basename(args.plan));
  await pickGlb.uploadFile(resolve(args.glb));
  await page.waitForFunction((name) => document.body.dataset.ready === '1' && (window.viewer.state.glbName === name || window.viewerErrors.length > 0), { timeout }, basename(args.glb));
  const picked = await page.evaluate(() => ({ errors: window.viewerErrors.length, cells: window.viewer.state.cells.size,
    counter: document.getElementById('step-counter').textContent, plan: window.viewer.state.planName }));
  check(picked.errors === 0 && picked.cells === plan.stats.cells && picked.plan === basename(args.plan) && picked.counter === `step 1 / ${n}`,
    `file pickers load the plan and the glTF (${picked.cells} cells, '${picked.counter}')`);

  // Dropping the two files on the page loads them (a synthetic drop of File objects).
  await page.evaluate(() => window.viewer.seek(window.viewer.state.duration));
  const dropped = await page.evaluate(async (glbUrl, planUrl) => {
    const transfer = new DataTransfer();
    for (const url of [glbUrl, planUrl]) {
      const blob = await (await fetch(url)).blob();
      transfer.items.add(new File([blob], url.split('/').pop()));
    }
    window.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
    const deadline = performance.now() + 60000;
    while (document.body.dataset.ready !== '1' || window.viewer.state.time !== 0) {
      if (performance.now() > deadline || window.viewerErrors.length) break;
      await new Promise((ok) => setTimeout(ok, 50));
    }
    return { errors: window.viewerErrors.length, t: window.viewer.state.time, cells: window.viewer.state.cells.size,
      counter: document.getElementById('step-counter').textContent };
  }, `data/${encodeURIComponent(basename(args.glb))}`, `data/${encodeURIComponent(basename(args.plan))}`);
  check(dropped.errors === 0 && dropped.t === 0 && dropped.cells === plan.stats.cells && dropped.counter === `step 1 / ${n}`,
    `dropping the two files loads them (${dropped.cells} cells, '${dropped.counter}')`);

  // ?step=N opens the page at the start of step N.
  await page.goto(`${url}&step=${middle}`, { waitUntil: 'load', timeout });
  await page.waitForFunction(() => document.body.dataset.ready === '1', { timeout });
  const direct = await page.evaluate(() => ({ counter: document.getElementById('step-counter').textContent, t: window.viewer.state.time }));
  check(direct.counter === `step ${middle} / ${n}` && Math.abs(direct.t - starts[middle - 1]) < 1e-6,
    `?step=${middle} opens at step ${middle} ('${direct.counter}', ${direct.t.toFixed(2)} s)`);

  // The .glb alone: the steps come from its extras.cellsat (when the export has them).
  const glbOnly = `${origin}/index.html?glb=data/${encodeURIComponent(basename(args.glb))}&step=${middle}`;
  await page.goto(glbOnly, { waitUntil: 'load', timeout });
  await page.waitForFunction(() => document.body.dataset.ready === '1', { timeout });
  const alone = await page.evaluate(() => ({ extras: Boolean(window.viewer.state.gltf && window.viewer.state.gltf.userData.cellsat),
    counter: document.getElementById('step-counter').textContent }));
  if (alone.extras) check(alone.counter === `step ${middle} / ${n}`, `the .glb alone (extras.cellsat) opens at step ${middle} ('${alone.counter}')`);
  else console.log('note: the .glb has no extras.cellsat; not checking the .glb alone');

  check(pageErrors.length === 0, `no page errors ${JSON.stringify(pageErrors)}`);
  check(failed.length === 0, `no failed requests ${JSON.stringify(failed)}`);
  check(offsite.length === 0, `no requests off the local server ${JSON.stringify(offsite)}`);
} catch (error) {
  check(false, `the test ran to its end (${error.message || error})`);
} finally {
  await browser.close();
  server.close();
}
console.log(failures ? `viewer_test: ${failures} check(s) failed` : 'viewer_test: all checks passed');
process.exit(failures ? 1 : 0);

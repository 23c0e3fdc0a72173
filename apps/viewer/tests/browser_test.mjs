// The viewer page in a real browser: Debian's Chromium, headless, driven by puppeteer-core.
//
//   node browser_test.mjs --sightline BIN --source SOURCE_DIR --work DIR [--page PAGE.html]
//       [--screenshot OUT.png [--screenshot-path I] [--screenshot-at F]]
//
// Writes a page with `sightline view` (the CRS A465 of experiment 3 moving along a path file
// written here, or --page: an existing page), loads it from the file system (no server), and
// checks: no console error, WebGL works, the canvas is not blank, moving the time slider moves
// the robot (two screenshots differ where the arm is, and the page's own robot box moves). With
// --screenshot it saves a screenshot of the page. Exit 0: passed, 1: failed, 77: skipped (no
// Chromium or no npm packages; CTest's SKIP_RETURN_CODE).

import {spawnSync} from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import {createRequire} from 'node:module';
import {fileURLToPath, pathToFileURL} from 'node:url';

const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) => {
  if (a.startsWith('--')) pairs.push([a.slice(2), all[i + 1]]);
  return pairs;
}, []));
const here = path.dirname(fileURLToPath(import.meta.url));
const web = path.resolve(here, '..', 'web');
const chromium = process.env.SIGHTLINE_CHROMIUM || '/usr/bin/chromium';

function skip(why) {
  console.log(`viewer_browser: skipped: ${why}`);
  process.exit(77);
}
if (!fs.existsSync(chromium)) skip(`no Chromium at ${chromium} (scripts/install-deps installs it)`);
let puppeteer;
try {
  puppeteer = createRequire(path.join(web, 'package.json'))('puppeteer-core');
} catch {
  skip(`no puppeteer-core in ${web}/node_modules (scripts/install-deps runs npm ci there)`);
}
if (!fs.existsSync(path.join(web, 'node_modules', 'three', 'build', 'three.module.min.js')))
  skip('three.js is not installed (scripts/install-deps)');

let failures = 0, checks = 0;
function check(ok, what) {
  ++checks;
  if (!ok) ++failures;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

const work = path.resolve(args.work || fs.mkdtempSync('/tmp/sightline-viewer-'));
fs.rmSync(work, {recursive: true, force: true});
fs.mkdirSync(work, {recursive: true});

let page = args.page && path.resolve(args.page);
if (!page) {
  // A path of the CRS A465 (six joints) that swings the arm: joint 1 from -1.2 to 1.2 rad,
  // joints 2, 3 and 5 bending, as sightline plan writes it (format 2).
  const samples = [];
  for (let k = 0; k <= 40; ++k) {
    const s = k / 40;
    samples.push({t: 0.1 * k, positions: [-1.2 + 2.4 * s, 0.3 * s, 0.6 - 0.4 * s, 0, 0.8 * s, 0]});
  }
  const pathFile = path.join(work, 'swing.json');
  fs.writeFileSync(pathFile, JSON.stringify({format_version: 2, waypoints: [
    samples[0].positions, samples[samples.length - 1].positions], trajectory: {samples}}));
  const source = path.resolve(args.source);
  const crs = path.join(source, 'datasets', 'robots', 'crs_a465');
  const exp3 = path.join(source, 'datasets', 'exp3_s_channel', 'scene');
  page = path.join(work, 'view.html');
  const run = spawnSync(args.sightline, ['view', '--robot', path.join(crs, 'crs_a465.urdf'),
    '--mount', path.join(crs, 'mount.yaml'), '--mesh', path.join(exp3, 'panel.ply'),
    '--env', path.join(exp3, 'pillar.ply'), '--env', path.join(exp3, 'frame.ply'),
    '--env', path.join(exp3, 'floor.ply'), '--target', '0.02,0.01,1.8', '--path', pathFile,
    '--title', 'browser test', '-o', page], {encoding: 'utf8'});
  check(run.status === 0, `sightline view writes the page (${run.stdout.trim()}${run.stderr.trim()})`);
  if (run.status !== 0) process.exit(1);
}

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--no-first-run', '--disable-quic', `--user-data-dir=${path.join(work, 'profile')}`],
});
try {
  const tab = await browser.newPage();
  await tab.setViewport({width: 1200, height: 800});
  const errors = [];
  tab.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  tab.on('pageerror', (e) => errors.push(String(e)));
  tab.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  const requests = [];
  tab.on('request', (r) => requests.push(r.url()));
  await tab.goto(pathToFileURL(page).href, {waitUntil: 'load'});
  await tab.waitForFunction(() => window.sightlineViewer?.ready || window.__failed,
    {timeout: 120000}).catch((e) => errors.push(`page not ready: ${e.message}`));

  const gl = await tab.evaluate(() => {
    const v = window.sightlineViewer;
    const c = v && v.renderer.getContext();
    return c ? {version: c.getParameter(c.VERSION), lost: c.isContextLost()} : null;
  });
  check(gl && !gl.lost, `WebGL works (${gl && gl.version})`);
  check(requests.every((u) => u.startsWith('file:') || u.startsWith('blob:') ||
    u.startsWith('data:')), `the page loads nothing from the network (${requests.length} requests)`);

  async function setSlider(value) {
    await tab.evaluate((v) => {
      const s = document.getElementById('slider');
      s.value = String(v);
      s.dispatchEvent(new Event('input'));
    }, value);
    return tab.evaluate(() => window.sightlineViewer.robotScreenBox());
  }
  const frames = await tab.evaluate(() => window.sightlineViewer.frameCount());
  check(frames > 1, `the path has ${frames} frames`);
  // Only the robot (and the camera inset, the time and the status text) should change: the
  // frustum, the line of sight and the sensor trail are hidden for the two screenshots.
  await tab.evaluate(() => ['frustum', 'sight', 'trail'].forEach(
    (n) => window.sightlineViewer.setLayer(n, false)));
  const boxA = await setSlider(0);
  const shotA = await tab.screenshot({encoding: 'base64'});
  const boxB = await setSlider(frames - 1);
  const shotB = await tab.screenshot({encoding: 'base64'});
  await tab.evaluate(() => ['frustum', 'sight', 'trail'].forEach(
    (n) => window.sightlineViewer.setLayer(n, true)));
  // What may change besides the arm: the inset, the panel (status) and the player (time).
  const changing = await tab.evaluate(() => ['inset-frame', 'panel', 'player'].map((id) => {
    const r = document.getElementById(id).getBoundingClientRect();
    return {left: r.left - 2, right: r.right + 2, top: r.top - 2, bottom: r.bottom + 2};
  }));

  // The screenshots (puppeteer's PNGs) decoded by the browser's own image decoder; the pixel
  // statistics computed in the page, so that no pixel array crosses over.
  const stats = await tab.evaluate(async (pngA, pngB, boxes, excluded) => {
    async function decode(b64) {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, img.width, img.height);
    }
    const a = await decode(pngA), b = await decode(pngB);
    const scale = a.width / window.innerWidth;
    let painted = 0;
    const colours = new Set();
    for (let i = 0; i < a.data.length; i += 4) {
      const d = Math.abs(a.data[i] - 0xee) + Math.abs(a.data[i + 1] - 0xf1) +
        Math.abs(a.data[i + 2] - 0xf4);
      if (d > 24) ++painted;
      colours.add((a.data[i] >> 3) << 10 | (a.data[i + 1] >> 3) << 5 | a.data[i + 2] >> 3);
    }
    const inside = (box, x, y) => x >= box.left * scale && x < box.right * scale &&
      y >= box.top * scale && y < box.bottom * scale;
    // The fraction of the pixels in `box` (all but those in `skip`) that differ.
    function differing(box, skip = []) {
      let changed = 0, total = 0;
      const x0 = Math.max(0, Math.floor(box.left * scale));
      const x1 = Math.min(a.width, Math.ceil(box.right * scale));
      const y0 = Math.max(0, Math.floor(box.top * scale));
      const y1 = Math.min(a.height, Math.ceil(box.bottom * scale));
      for (let y = y0; y < y1; ++y) {
        for (let x = x0; x < x1; ++x) {
          if (skip.some((s) => inside(s, x, y))) continue;
          const i = 4 * (y * a.width + x);
          ++total;
          if (Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) +
            Math.abs(a.data[i + 2] - b.data[i + 2]) > 30) ++changed;
        }
      }
      return total ? changed / total : 0;
    }
    const all = {left: 0, top: 0, right: window.innerWidth, bottom: window.innerHeight};
    return {painted: painted / (a.width * a.height), colours: colours.size,
      differing: [differing(boxes[0]), differing(boxes[1]),
        differing(all, [...boxes, ...excluded])]};
  }, shotA, shotB, [boxA, boxB], changing);

  check(stats.painted > 0.05 && stats.colours > 50, `the canvas is not blank ` +
    `(${(100 * stats.painted).toFixed(1)} % painted, ${stats.colours} colours)`);
  // Moving the slider moves the robot: its box on the canvas moves, and the screenshots differ
  // inside the boxes of the arm at both times, not away from it.
  const moved = ['left', 'right', 'top', 'bottom'].reduce((s, k) => s + Math.abs(boxA[k] - boxB[k]), 0);
  check(moved > 20, `the robot's box on the canvas changes between the first and last frame ` +
    `(its edges move ${moved.toFixed(0)} px in all)`);
  const [inA, inB, outside] = stats.differing;
  check(inA > 0.05 && inB > 0.05, `the screenshots differ where the arm is ` +
    `(${(100 * inA).toFixed(1)} % of its first box, ${(100 * inB).toFixed(1)} % of its last)`);
  check(outside < 0.01,
    `the screenshots agree away from the arm (${(100 * outside).toFixed(2)} % differ)`);

  // Every switch hides and shows its layer without an error.
  const layers = await tab.evaluate(() => {
    const names = [...document.querySelectorAll('#toggles input')].map((i) => i.dataset.layer);
    for (const n of names) { window.sightlineViewer.setLayer(n, false); window.sightlineViewer.setLayer(n, true); }
    return names;
  });
  check(['occluders', 'front', 'separating', 'robot', 'frustum', 'sight'].every((n) => layers.includes(n)),
    `the layers can be switched: ${layers.join(', ')}`);
  // Play runs the clock.
  await tab.evaluate(() => { window.sightlineViewer.setFrame(0); window.sightlineViewer.play(true); });
  await new Promise((r) => setTimeout(r, 3000));
  const played = await tab.evaluate(() => { const f = window.sightlineViewer.frame; window.sightlineViewer.play(false); return f; });
  check(played > 0, `play advances the frame (to ${played} after 3 s)`);

  if (args.screenshot) {
    // --screenshot-path I: which path; --screenshot-at F: where along it (0..1).
    await tab.evaluate((i) => window.sightlineViewer.setPath(i), Number(args['screenshot-path'] ?? 0));
    const n = await tab.evaluate(() => window.sightlineViewer.frameCount());
    await setSlider(Math.round((n - 1) * Number(args['screenshot-at'] ?? 0.5)));
    await tab.screenshot({path: args.screenshot});
    console.log(`wrote ${args.screenshot}`);
  }
  check(errors.length === 0, `no console error${errors.length ? ': ' + errors.join(' | ') : ''}`);
} finally {
  await browser.close();
}
console.log(`${checks - failures} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);

// The replay page in a real browser: Debian's Chromium, headless, driven by playwright-core
// (no browser download). rspm/tests/it/replay_browser.rs makes a replay of a run and runs this
// with node's test runner; by hand:
//
//   REPLAY_HTML=out/r.html REPLAY_CSV=out/run/table4-upper-stbc.csv \
//     node --test --test-reporter=spec replay/test/browser.test.mjs
//
// REPLAY_TIMES (default "3.75,6.25": the extremes of table4's 25° sine at 0.2 Hz) are the
// two times opened as #t=...; REPLAY_SHOTS, if set, is a folder for the screenshots.
import { after, before, describe, it } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';
import { decodePng } from './png.mjs';

const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const html = process.env.REPLAY_HTML;
const csvPath = process.env.REPLAY_CSV;
const shots = process.env.REPLAY_SHOTS;
const [T1, T2] = (process.env.REPLAY_TIMES || '3.75,6.25').split(',').map(Number);
if (!html || !csvPath) throw new Error('set REPLAY_HTML (a replay page) and REPLAY_CSV (its run CSV)');

// The run CSV's rows, by their exact time (the page carries the run's f64 values).
const rows = new Map();
{
  const [header, ...lines] = fs.readFileSync(csvPath, 'utf8').trimEnd().split('\n');
  const names = header.split(',');
  for (const line of lines) {
    const v = line.split(',').map(Number);
    const row = Object.fromEntries(names.map((n, i) => [n, v[i]]));
    rows.set(row.t_s, row);
  }
}
const DEG = 180 / Math.PI;
const url = pathToFileURL(path.resolve(html)).href;

let context;
let page;
const problems = [];
const requests = [];

before(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'rspm-replay-chromium-'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 860 },
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      // WebGL on the CPU (SwiftShader), as a machine without a GPU has it.
      '--enable-unsafe-swiftshader',
    ],
  });
  page = await context.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`uncaught: ${e.message}`));
  page.on('request', (r) => requests.push(r.url()));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
});

after(async () => {
  await context?.close();
});

const state = () => page.evaluate(() => window.replayState);

/// Opens (or moves the open page to) #t=<t> and waits until that frame is drawn.
async function openAt(t) {
  if (page.url().startsWith(url)) {
    await page.evaluate((h) => {
      window.location.hash = h;
    }, `#t=${t}`);
  } else {
    await page.goto(`${url}#t=${t}`);
  }
  await page.waitForFunction(
    (t) =>
      window.replayState?.ready &&
      window.replayState.rendered_frame === window.replayState.frame &&
      Math.abs(window.replayState.t_s - t) < 1,
    t,
    { timeout: 20000 },
  );
  return state();
}

async function canvasShot(name) {
  const canvas = page.locator('#scene');
  const box = await canvas.boundingBox();
  const png = await canvas.screenshot();
  if (shots) fs.writeFileSync(path.join(shots, name), png);
  return { image: decodePng(png), box };
}

/// Q(x) = Rx(phi) · Ry(theta) · Rz(psi) (docs/model.md §1), as rows.
function rotation(phi, theta, psi) {
  const mul = (a, b) => a.map((r) => [0, 1, 2].map((j) => r[0] * b[0][j] + r[1] * b[1][j] + r[2] * b[2][j]));
  const [c1, s1, c2, s2, c3, s3] = [Math.cos(phi), Math.sin(phi), Math.cos(theta), Math.sin(theta), Math.cos(psi), Math.sin(psi)];
  const rx = [[1, 0, 0], [0, c1, -s1], [0, s1, c1]];
  const ry = [[c2, 0, s2], [0, 1, 0], [-s2, 0, c2]];
  const rz = [[c3, -s3, 0], [s3, c3, 0], [0, 0, 1]];
  return mul(mul(rx, ry), rz);
}

const pixel = (img, x, y) => img.rgba.subarray((y * img.width + x) * 4, (y * img.width + x) * 4 + 4);

describe('rspm replay page in headless Chromium', () => {
  const seen = {};

  it('decodes a screenshot of a known page right (the checks below rely on it)', async () => {
    await page.setContent(
      '<body style="margin:0;background:#fff"><div style="position:absolute;left:40px;top:30px;width:50px;height:20px;background:#123456"></div></body>',
    );
    const img = decodePng(await page.screenshot({ clip: { x: 0, y: 0, width: 120, height: 80 } }));
    assert.equal(img.width, 120);
    assert.deepEqual([...pixel(img, 60, 40)], [0x12, 0x34, 0x56, 255]);
    assert.deepEqual([...pixel(img, 10, 10)], [255, 255, 255, 255]);
    assert.deepEqual([...pixel(img, 95, 40)], [255, 255, 255, 255]);
  });

  for (const [label, t] of [
    ['first', T1],
    ['second', T2],
  ]) {
    it(`shows the CSV's frame nearest t = ${t} s from #t=${t}`, async () => {
      const s = await openAt(t);
      assert.deepEqual(s.errors, [], 'the page reported errors');
      // The frame nearest t: within half a frame interval.
      assert.ok(Math.abs(s.t_s - t) <= 0.5 / s.fps + 1e-9, `frame at ${s.t_s} s for #t=${t}`);
      const row = rows.get(s.t_s);
      assert.ok(row, `the page's frame time ${s.t_s} s is no sample of the CSV`);
      assert.deepEqual(s.x_rad, [row.x_phi_rad, row.x_theta_rad, row.x_psi_rad], 'pose x [rad]');
      assert.deepEqual(s.x_d_rad, [row.xd_phi_rad, row.xd_theta_rad, row.xd_psi_rad], 'desired pose [rad]');
      assert.deepEqual(s.tau_nm, [row.tau1_nm, row.tau2_nm, row.tau3_nm], 'torques [N·m]');
      const eNorm = Math.hypot(row.e_phi_rad, row.e_theta_rad, row.e_psi_rad) * DEG;
      assert.ok(Math.abs(s.e_norm_deg - eNorm) <= 1e-12 * Math.max(1, eNorm), `|e_x| ${s.e_norm_deg} vs ${eNorm} deg`);
      // What a reader sees: the same numbers in the page's labelled degrees.
      assert.equal(await page.textContent('#time'), `t = ${s.t_s.toFixed(3)} s`);
      const shown = await Promise.all(['#x0', '#x1', '#x2'].map((id) => page.textContent(id)));
      assert.deepEqual(
        shown,
        [row.x_phi_rad, row.x_theta_rad, row.x_psi_rad].map((v) => (v * DEG).toFixed(4)),
        'pose [deg] in the panel',
      );
      const shot = await canvasShot(`replay-t${t}.png`);
      if (shots) await page.screenshot({ path: path.join(shots, `replay-page-t${t}.png`) });
      const chart = decodePng(await page.locator('#chart').screenshot());
      seen[label] = { state: s, shot, chart };
    });
  }

  it('draws the robot: the canvas is not blank', () => {
    assert.deepEqual(Object.keys(seen), ['first', 'second'], 'both frames were opened');
    for (const { shot } of Object.values(seen)) {
      const { image } = shot;
      const bg = pixel(image, 2, 2);
      let differing = 0;
      const colours = new Set();
      for (let i = 0; i < image.width * image.height; i++) {
        const p = image.rgba.subarray(i * 4, i * 4 + 4);
        if (Math.abs(p[0] - bg[0]) + Math.abs(p[1] - bg[1]) + Math.abs(p[2] - bg[2]) > 30) differing += 1;
        colours.add((p[0] << 16) | (p[1] << 8) | p[2]);
      }
      const share = differing / (image.width * image.height);
      assert.ok(share > 0.05, `only ${(share * 100).toFixed(2)} % of the canvas differs from its background`);
      assert.ok(colours.size > 200, `only ${colours.size} colours: not a shaded 3D scene`);
    }
  });

  it("draws the platform at the CSV's pose, so the two frames differ where it is", () => {
    assert.deepEqual(Object.keys(seen), ['first', 'second'], 'both frames were opened');
    const masks = [];
    for (const { state: s, shot } of Object.values(seen)) {
      const { image, box } = shot;
      const scale = image.width / box.width;
      // Where the platform must be: its outline turned by Q(x) of the CSV's pose (docs/model.md §1,
      // computed here, not by the page) and projected with the page's camera.
      const row = rows.get(s.t_s);
      const q = rotation(row.x_phi_rad, row.x_theta_rad, row.x_psi_rad);
      const m = s.camera_matrix;
      const expected = { left: Infinity, right: -Infinity, top: Infinity, bottom: -Infinity };
      for (const p of s.platform_outline) {
        const w = [0, 1, 2].map((r) => q[r][0] * p[0] + q[r][1] * p[1] + q[r][2] * p[2]);
        const clip = [0, 1, 3].map((r) => m[r] * w[0] + m[4 + r] * w[1] + m[8 + r] * w[2] + m[12 + r]);
        const x = ((clip[0] / clip[2] + 1) / 2) * image.width;
        const y = ((1 - clip[1] / clip[2]) / 2) * image.height;
        expected.left = Math.min(expected.left, x);
        expected.right = Math.max(expected.right, x);
        expected.top = Math.min(expected.top, y);
        expected.bottom = Math.max(expected.bottom, y);
      }
      // Where it is: the platform is the only gold in the scene (olive under the ghost);
      // a pixel counts if its 3×3 neighbourhood is gold too, which drops the edges where
      // antialiasing blends red and green into brown.
      const gold = new Uint8Array(image.width * image.height);
      for (let y = 0; y < image.height; y++) {
        for (let x = 0; x < image.width; x++) {
          const [r, g, b] = pixel(image, x, y);
          gold[y * image.width + x] = r > b + 25 && g > b + 15 && r + 10 >= g ? 1 : 0;
        }
      }
      const mask = new Uint8Array(image.width * image.height);
      const found = { left: Infinity, right: -Infinity, top: Infinity, bottom: -Infinity };
      let n = 0;
      for (let y = 1; y + 1 < image.height; y++) {
        for (let x = 1; x + 1 < image.width; x++) {
          let all = 1;
          for (let dy = -1; dy <= 1; dy++) for (let dx = -1; dx <= 1; dx++) all &= gold[(y + dy) * image.width + x + dx];
          if (all) {
            mask[y * image.width + x] = 1;
            n += 1;
            found.left = Math.min(found.left, x);
            found.right = Math.max(found.right, x);
            found.top = Math.min(found.top, y);
            found.bottom = Math.max(found.bottom, y);
          }
        }
      }
      const tolerance = 10 * scale;
      const where = `t = ${s.t_s} s: platform drawn in x ${found.left}..${found.right}, y ${found.top}..${found.bottom} px; the CSV's pose puts it in x ${expected.left.toFixed(0)}..${expected.right.toFixed(0)}, y ${expected.top.toFixed(0)}..${expected.bottom.toFixed(0)}`;
      assert.ok(n > 0.005 * image.width * image.height, `only ${n} platform pixels; ${where}`);
      for (const side of ['left', 'top']) assert.ok(found[side] >= expected[side] - tolerance, where);
      for (const side of ['right', 'bottom']) assert.ok(found[side] <= expected[side] + tolerance, where);
      const width = (b) => b.right - b.left;
      const height = (b) => b.bottom - b.top;
      assert.ok(width(found) > 0.7 * width(expected) && height(found) > 0.7 * height(expected), where);
      masks.push(mask);
    }
    let union = 0;
    let moved = 0;
    for (let i = 0; i < masks[0].length; i++) {
      union += masks[0][i] | masks[1][i];
      moved += masks[0][i] ^ masks[1][i];
    }
    assert.ok(moved > 0.3 * union, `the platform covers nearly the same pixels at both times (${moved} of ${union} differ)`);
  });

  it('draws a frame shown again exactly as before', async () => {
    assert.ok(seen.first, 'the first frame was opened');
    const before = seen.first.shot.image;
    await openAt(T1);
    const again = (await canvasShot('replay-again.png')).image;
    let same = 0;
    for (let i = 0; i < again.rgba.length; i += 4) {
      const d =
        Math.abs(again.rgba[i] - before.rgba[i]) +
        Math.abs(again.rgba[i + 1] - before.rgba[i + 1]) +
        Math.abs(again.rgba[i + 2] - before.rgba[i + 2]);
      if (d <= 6) same += 1;
    }
    assert.ok(same > 0.999 * (again.rgba.length / 4), 'the same frame drawn twice differs');
  });

  it("the error-norm history's cursor sits at each frame's time", () => {
    // The cursor is the chart's only red (#d1495b); its column must move right with t,
    // in proportion to the time.
    const column = (img) => {
      const xs = [];
      for (let x = 0; x < img.width; x++) {
        let red = 0;
        for (let y = 0; y < img.height; y++) {
          const p = pixel(img, x, y);
          if (p[0] > 170 && p[1] < 120 && p[2] < 130) red += 1;
        }
        if (red > img.height / 3) xs.push(x);
      }
      assert.ok(xs.length > 0, 'no cursor in the chart');
      return xs.reduce((s, x) => s + x, 0) / xs.length;
    };
    assert.deepEqual(Object.keys(seen), ['first', 'second'], 'both frames were opened');
    const c1 = column(seen.first.chart);
    const c2 = column(seen.second.chart);
    const w = seen.first.chart.width;
    assert.ok(c2 > c1, `cursor at ${c1} px for t = ${seen.first.state.t_s} s, ${c2} px for ${seen.second.state.t_s} s`);
    // From one time to the other it moves by the share of the run between them, of the
    // plot's width (between 80 % and 100 % of the canvas, the rest axes and labels).
    const run = Math.max(...rows.keys()) - Math.min(...rows.keys());
    const share = (seen.second.state.t_s - seen.first.state.t_s) / run;
    const moved = (c2 - c1) / w;
    assert.ok(moved > 0.8 * share && moved < 1.0 * share + 2 / w, `moved ${moved} of the width for ${share} of the run`);
  });

  it('plays: Play advances the frame at the chosen speed, Pause stops it', async () => {
    await openAt(T1);
    await page.selectOption('#speed', '2');
    const start = await state();
    await page.click('#play');
    await page.waitForTimeout(600);
    const playing = await state();
    assert.equal(playing.playing, true);
    assert.equal(playing.speed, 2);
    assert.ok(playing.t_s > start.t_s + 0.2, `t went from ${start.t_s} to ${playing.t_s} s in 0.6 s at 2×`);
    await page.click('#play');
    // A loaded machine may take a moment to handle the click: wait (up to 2 s) until the
    // page says it paused, then the frame must hold still.
    let paused = await state();
    for (let i = 0; paused.playing && i < 20; i++) {
      await page.waitForTimeout(100);
      paused = await state();
    }
    assert.equal(paused.playing, false, 'Pause did not stop the play');
    await page.waitForTimeout(300);
    const later = await state();
    assert.equal(later.playing, false);
    assert.equal(later.frame, paused.frame, 'the frame moved while paused');
  });

  it('logged no error and asked for nothing but the file itself', () => {
    assert.deepEqual(problems, []);
    const other = requests.filter((r) => r.split('#')[0] !== url);
    assert.deepEqual(other, [], 'requests beyond the replay file');
  });
});

// Browser test of `galileo view` (CTest label browser): a short mpc run (mode mpc) or an
// offline solve (mode solve) becomes a replay, headless Chromium opens it with no network,
// and the screenshots must show a scene, the robot in it, and the robot moved by the time
// slider.
//
// node viewer_browser_test.mjs GALILEO mpc|solve FILE NPM_DIR SCRATCH
// Exit codes: 0 passed, 1 failed, 77 skipped: only when Chromium is missing or cannot start.
import { execFileSync } from 'node:child_process';
import { accessSync, constants, mkdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const SKIP = 77;
const [galileo, mode, file, npmDir, scratch] = process.argv.slice(2);
if (!scratch || !['mpc', 'solve'].includes(mode)) {
  console.error('usage: viewer_browser_test.mjs GALILEO mpc|solve FILE NPM_DIR SCRATCH');
  process.exit(1);
}
const failures = [];
const started = Date.now();
const check = (ok, what) => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what} [${((Date.now() - started) / 1000).toFixed(1)} s]`);
  if (!ok) failures.push(what);
};

function findChromium() {
  if (process.env.GALILEO_CHROMIUM) return process.env.GALILEO_CHROMIUM;
  for (const dir of (process.env.PATH || '').split(path.delimiter)) {
    for (const name of ['chromium', 'chromium-browser']) {
      const file = path.join(dir, name);
      try {
        accessSync(file, constants.X_OK);
        return file;
      } catch {}
    }
  }
  return null;
}

// Pixel statistics of PNG screenshots, decoded by the browser itself in a blank page.
async function analyse(page, pngs, box) {
  return page.evaluate(async ({ images, box }) => {
    const decode = async (b64) => {
      const img = new Image();
      img.src = `data:image/png;base64,${b64}`;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, c.width, c.height);
    };
    const [a, b] = await Promise.all(images.map(decode));
    const colours = new Set();
    let changed = 0, changedInBox = 0, boxArea = 0;
    const inBox = (x, y) => box && x >= box.x0 && x <= box.x1 && y >= box.y0 && y <= box.y1;
    for (let y = 0; y < a.height; ++y) {
      for (let x = 0; x < a.width; ++x) {
        const i = 4 * (y * a.width + x);
        colours.add((a.data[i] >> 3) << 10 | (a.data[i + 1] >> 3) << 5 | (a.data[i + 2] >> 3));
        if (inBox(x, y)) ++boxArea;
        if (!b) continue;
        const d = Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) +
                  Math.abs(a.data[i + 2] - b.data[i + 2]);
        if (d > 30) {
          ++changed;
          if (inBox(x, y)) ++changedInBox;
        }
      }
    }
    return { width: a.width, height: a.height, colours: colours.size, changed, changedInBox, boxArea };
  }, { images: pngs.map((p) => p.toString('base64')), box });
}

async function main() {
  rmSync(scratch, { recursive: true, force: true });
  mkdirSync(scratch, { recursive: true });
  const run = path.join(scratch, 'run'), html = path.join(scratch, 'replay.html');
  const args = mode === 'mpc' ? ['mpc', file, '--duration', '0.6', '--quiet', '--out', run]
                              : ['solve', file, '--quiet', '--out', run];
  execFileSync(galileo, args, { stdio: 'inherit' });
  execFileSync(galileo, ['view', run, '--out', html], { stdio: 'inherit' });
  console.log(`replay: ${(statSync(html).size / 1e6).toFixed(2)} MB`);

  const chromiumPath = findChromium();
  if (!chromiumPath) {
    console.log('SKIP: Chromium not found (scripts/setup installs Debian\'s chromium; or set GALILEO_CHROMIUM)');
    return SKIP;
  }
  // playwright-core is not optional: scripts/setup installs it next to three.js.
  const { chromium } = createRequire(path.join(npmDir, 'package.json'))('playwright-core');
  let browser;
  try {
    browser = await chromium.launch({
      executablePath: chromiumPath,
      // Software WebGL, and none of Chromium's own network traffic.
      args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
      timeout: 30000,
    });
  } catch (e) {
    console.log(`SKIP: Chromium (${chromiumPath}) cannot be launched: ${e.message.split('\n')[0]}`);
    return SKIP;
  }
  try {
    const page = await browser.newPage({ viewport: { width: 960, height: 640 } });
    const errors = [], requests = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    const url = pathToFileURL(html).href;
    await page.route('**/*', (route) => {
      const u = route.request().url();
      if (u === url || u.startsWith('blob:') || u.startsWith('data:')) return route.continue();
      requests.push(u);
      return route.abort();
    });
    await page.goto(url);
    await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 30000 });
    check(await page.evaluate(() => document.body.dataset.ready) === 'true', 'the replay starts');
    check(errors.length === 0, `no page errors ${errors.length ? JSON.stringify(errors) : ''}`);
    check(requests.length === 0, `no network requests ${requests.length ? JSON.stringify(requests) : ''}`);

    const view = page.locator('#view');
    const shot = () => view.screenshot();
    const analysis = await browser.newPage();
    const frames = await page.evaluate(() => window.galileoReplay.frames);
    const box0 = await page.evaluate(() => window.galileoReplay.robotScreenBox());
    const first = await shot();
    writeFileSync(path.join(scratch, 'replay_first.png'), first);
    const again = await shot();

    const blank = await analyse(analysis, [first]);
    check(blank.colours > 50, `the canvas is not blank (${blank.colours} colours)`);
    const steady = await analyse(analysis, [first, again], box0);
    check(steady.changed === 0, `a paused frame renders the same twice (${steady.changed} pixels differ)`);

    check(box0.x1 - box0.x0 > 50 && box0.y1 - box0.y0 > 30 && box0.x0 >= 0 && box0.x1 <= blank.width,
          `the robot is in view (${JSON.stringify(box0)})`);
    await page.getByLabel('robot').uncheck();
    const noRobot = await shot();
    await page.getByLabel('robot').check();
    const robot = await analyse(analysis, [first, noRobot], box0);
    check(robot.changedInBox > 0.1 * robot.boxArea && robot.changedInBox > 0.9 * robot.changed,
          `the robot occupies pixels: ${robot.changedInBox} of its box's ${robot.boxArea}, ` +
          `${robot.changed} in all, differ without it`);

    // The slider, as a person moves it: focused, then the End key.
    await page.locator('#slider').focus();
    await page.keyboard.press('End');
    check(await page.evaluate(() => window.galileoReplay.frame()) === frames - 1, `the slider reaches the last of ${frames} frames`);
    const box1 = await page.evaluate(() => window.galileoReplay.robotScreenBox());
    const last = await shot();
    writeFileSync(path.join(scratch, 'replay_last.png'), last);
    const union = { x0: Math.min(box0.x0, box1.x0), y0: Math.min(box0.y0, box1.y0),
                    x1: Math.max(box0.x1, box1.x1), y1: Math.max(box0.y1, box1.y1) };
    const moved = await analyse(analysis, [first, last], union);
    check(moved.changedInBox > 500, `moving the slider moves the robot (${moved.changedInBox} pixels differ)`);
    const label = await page.locator('#time').textContent();
    const [now, end] = (label.match(/[\d.]+/g) || []).map(Number);
    check(now === end && end > 0.5, `the time label follows the slider (${label})`);

    await page.keyboard.press('Home');
    await page.getByRole('button', { name: 'play' }).click();
    await page.waitForFunction(() => window.galileoReplay.frame() > 5, null, { timeout: 10000 }).catch(() => {});
    check(await page.evaluate(() => window.galileoReplay.frame()) > 5, 'play advances the frames');
  } finally {
    await browser.close();
  }
  console.log(failures.length ? `${failures.length} check(s) failed` : 'viewer browser test: all checks passed');
  return failures.length ? 1 : 0;
}

main().then((code) => process.exit(code), (e) => {
  console.error(`FAIL ${e.stack || e}`);
  process.exit(1);
});

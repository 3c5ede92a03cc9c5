// Drives headless Chromium (Debian's chromium, software WebGL) against aar-viewer's page
// and checks what a person would see. Used by tests/viewer/test_viewer.py.
//
//   node check.js live URL OUT_DIR        a running federation (URL may be the path of the
//                                         viewer.json still to come: the browser starts first)
//   node check.js recording URL OUT_DIR   a recording: pause, step, play
//
// Prints one JSON line of what it measured; exits 0 when every check held, 1 otherwise
// (the failed checks listed), 3 when it could not start a browser.
const puppeteer = require('puppeteer-core');
const fs = require('fs');
const path = require('path');

const [mode, url, out] = process.argv.slice(2);
const chromium = process.env.AAR_CHROMIUM || '/usr/bin/chromium';
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const failed = [];
const result = { mode, url };
const check = (ok, what) => { if (!ok) failed.push(what); };

// The 3D canvas, read back (the renderer keeps its drawing buffer): a 64 x 40 grid of
// grey levels, their spread, and how many distinct levels there are.
async function pixels(page) {
  return page.evaluate(() => {
    const c = document.getElementById('view');
    const w = 64, h = 40;
    const t = document.createElement('canvas');
    t.width = w; t.height = h;
    const g = t.getContext('2d');
    g.drawImage(c, 0, 0, w, h);
    const d = g.getImageData(0, 0, w, h).data;
    const v = [];
    for (let i = 0; i < d.length; i += 4) v.push(Math.round((d[i] + d[i + 1] + d[i + 2]) / 3));
    const mean = v.reduce((a, b) => a + b, 0) / v.length;
    const sd = Math.sqrt(v.reduce((a, b) => a + (b - mean) * (b - mean), 0) / v.length);
    return { v, sd, levels: new Set(v).size };
  });
}
const diff = (a, b) => a.v.reduce((s, x, i) => s + Math.abs(x - b.v[i]), 0) / a.v.length;
const view = (page) => page.evaluate(() => {
  const s = window.aarViewer, f = s.last;
  if (!f) return { frames: s.frames };
  const r = f.receivers[0], d = f.drogues[0];
  return { frames: s.frames, t: f.t, step: f.step, drogue: d && d.p, probe: r && r.probe, receivers: f.receivers.length,
           panel: document.getElementById('receivers').innerText, status: document.getElementById('status').innerText,
           playback: f.playback || null };
});
const moved = (a, b) => Array.isArray(a) && Array.isArray(b) && a.some((x, i) => Math.abs(x - b[i]) > 1e-6);

async function main() {
  let browser;
  try {
    browser = await puppeteer.launch({
      executablePath: chromium, headless: true,
      args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
             '--window-size=1280,800'],
    });
  } catch (e) {
    console.log(JSON.stringify({ mode, error: `cannot start ${chromium}: ${e.message}` }));
    process.exit(3);
  }
  const page = await browser.newPage();
  await page.setViewport({ width: 1024, height: 640 });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  let target = url;
  if (!/^http/.test(url)) {  // the viewer's viewer.json, once it is written
    process.stderr.write('READY\n');  // the browser is up: the test may start the run
    const w0 = Date.now();
    while (!fs.existsSync(url) && Date.now() - w0 < 120000) await sleep(50);
    target = JSON.parse(fs.readFileSync(url, 'utf8')).url;
    result.url = target;
  }
  await page.goto(target, { waitUntil: 'load', timeout: 20000 });
  const t0 = Date.now();
  while (Date.now() - t0 < 20000) {
    const v = await view(page);
    if (v.frames > 0 && v.drogue && v.probe) break;
    await sleep(100);
  }
  const a = await view(page);
  result.first = a;
  check(a.frames > 0, 'no frame arrived over the WebSocket');
  check(a.drogue && a.probe, 'no drogue or probe position arrived');
  check(errors.length === 0, `page errors: ${errors.join('; ')}`);
  const webgl = await page.evaluate(() => {
    const g = document.createElement('canvas').getContext('webgl2') || document.createElement('canvas').getContext('webgl');
    const x = g && g.getExtension('WEBGL_debug_renderer_info');
    return g ? (x ? g.getParameter(x.UNMASKED_RENDERER_WEBGL) : 'webgl') : null;
  });
  result.webgl = webgl;
  check(!!webgl, 'no WebGL in the browser');

  if (mode === 'live') {
    await sleep(300);
    const p1 = await pixels(page);
    const s1 = await page.screenshot({ path: path.join(out, 'viewer-1.png') });
    await sleep(1000);
    const b = await view(page);
    const p2 = await pixels(page);
    const s2 = await page.screenshot({ path: path.join(out, 'viewer.png') });
    result.second = b;
    result.canvas = { sd: p1.sd, levels: p1.levels, diff_1s: diff(p1, p2) };
    check(b.frames > a.frames, 'no new frame within a second');
    check(b.t > a.t, 'simulated time did not move on');
    check(moved(a.drogue, b.drogue), 'the drogue did not move');
    check(moved(a.probe, b.probe), 'the probe did not move');
    check(/receiver 1: attempt/.test(b.panel), `attempt panel empty: ${b.panel}`);
    check(a.status !== b.status, 'the panel did not update');
    check(p1.sd > 5 && p1.levels > 8, `the 3D canvas is blank (grey spread ${p1.sd.toFixed(1)}, ${p1.levels} levels)`);
    check(result.canvas.diff_1s > 0.05, `the 3D canvas did not change in 1 s (mean difference ${result.canvas.diff_1s})`);
    check(!s1.equals(s2), 'the two screenshots 1 s apart are identical');
  } else {
    // Recording: pause, seek to a quarter, one step, seek to the middle, play.
    const seek = (v) => page.evaluate((x) => {
      const s = document.getElementById('slider'); s.value = String(x); s.dispatchEvent(new Event('input'));
    }, v);
    await page.click('#pause');
    await sleep(300);
    await seek(250);
    await sleep(400);
    const p = await view(page);
    await sleep(600);
    const q = await view(page);
    check(p.playback && !q.playback.playing, 'pause: still playing');
    check(p.playback && q.playback.head === p.playback.head, 'pause: the head moved');
    const px1 = await pixels(page);
    await page.click('#step');
    await sleep(500);
    const r = await view(page);
    result.step = { before: q.playback && q.playback.head, after: r.playback && r.playback.head };
    check(r.playback.head > q.playback.head && r.playback.head - q.playback.head < 0.05,
          `step: the head went from ${q.playback.head} to ${r.playback.head} (one step expected)`);
    check(!r.playback.playing, 'step: playing afterwards');
    check(Math.abs(q.playback.head - (0.75 * q.playback.t0 + 0.25 * q.playback.t1)) < 0.05, `seek: head ${q.playback.head}`);
    // Seek to the middle with the slider's message, then play a second.
    await seek(500);
    await sleep(500);
    const m = await view(page);
    check(Math.abs(m.playback.head - (m.playback.t0 + m.playback.t1) / 2) < 0.5, `seek: head ${m.playback.head}`);
    await page.click('#play');
    await sleep(1200);
    const n = await view(page);
    const px2 = await pixels(page);
    await page.screenshot({ path: path.join(out, 'viewer-recording.png') });
    result.play = { from: m.playback.head, to: n.playback.head };
    check(n.playback.head > m.playback.head + 0.5, 'play: the head did not move on');
    check(moved(m.drogue, n.drogue), 'play: the drogue did not move');
    check(px1.sd > 5 && px1.levels > 8, `the 3D canvas is blank (grey spread ${px1.sd.toFixed(1)})`);
    result.canvas = { sd: px1.sd, levels: px1.levels, diff: diff(px1, px2) };
    check(result.canvas.diff > 0.05, 'the 3D canvas did not change after seek and play');
    check(/receiver 1: attempt/.test(n.panel), `attempt panel empty: ${n.panel}`);
  }
  await browser.close();
  result.failed = failed;
  console.log(JSON.stringify(result));
  process.exit(failed.length ? 1 : 0);
}
main().catch((e) => { console.log(JSON.stringify({ mode, error: String(e.stack || e), failed })); process.exit(1); });

// Keeps a headless Chromium on the viewer's page for a while (the viewer's cost with a
// browser attached: services/viewer/README.md). node hold.js VIEWER_JSON SECONDS
const puppeteer = require('puppeteer-core');
const fs = require('fs');
const [info, seconds] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
(async () => {
  const browser = await puppeteer.launch({
    executablePath: process.env.AAR_CHROMIUM || '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=1024,640'],
  });
  const page = await browser.newPage();
  await page.setViewport({ width: 1024, height: 640 });
  const t0 = Date.now();
  while (!fs.existsSync(info) && Date.now() - t0 < 120000) await sleep(50);
  await page.goto(JSON.parse(fs.readFileSync(info, 'utf8')).url);
  await sleep(Number(seconds) * 1000);
  console.log(JSON.stringify(await page.evaluate(() => ({ frames: window.aarViewer.frames }))));
  await browser.close();
})();

// The browser test of `overcast report` (run by browser_report.sh): headless Chromium (Debian's
// /usr/bin/chromium driven by playwright-core, no browser download) opens the page from file://
// with the network off and checks that it needs nothing else: no console errors or warnings, no
// request other than the file itself, every image decoded, the charts present, nothing wider than
// a 1200 px window. It saves a
// full-page screenshot at half scale.
// Usage: node browser_report.js PLAYWRIGHT_CORE_DIR REPORT.html SCREENSHOT.png
'use strict';
const [pkg, html, shot] = process.argv.slice(2);
const { chromium } = require(pkg);
const path = require('path');

(async () => {
  const browser = await chromium.launch({
    executablePath: process.env.OVERCAST_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
  });
  const problems = [];
  try {
    // Half scale: the whole page in one small PNG (docs/report.png is a copy of it).
    const context = await browser.newContext({ offline: true, viewport: { width: 1200, height: 900 }, deviceScaleFactor: 0.5 });
    const page = await context.newPage();
    page.on('console', (m) => {
      if (m.type() === 'error' || m.type() === 'warning') problems.push(`console ${m.type()}: ${m.text()}`);
    });
    page.on('pageerror', (e) => problems.push(`page error: ${e}`));
    page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
    const url = 'file://' + path.resolve(html);
    page.on('request', (r) => {
      if (r.url() !== url && !r.url().startsWith('data:')) problems.push(`request to ${r.url()}`);
    });
    const response = await page.goto(url, { waitUntil: 'load' });
    if (!response || !response.ok()) problems.push(`cannot load ${url}`);
    const info = await page.evaluate(async () => {
      const images = [...document.images];
      await Promise.all(images.map((i) => (i.decode ? i.decode().catch(() => {}) : Promise.resolve())));
      return {
        images: images.map((i) => ({ alt: i.alt, w: i.naturalWidth, h: i.naturalHeight, complete: i.complete })),
        svgs: document.querySelectorAll('svg').length,
        budget: document.querySelectorAll('#budget svg').length,
        topview: document.querySelectorAll('svg.topview circle').length,
        heatscale: document.querySelectorAll('svg.heatscale').length,
        leakRows: document.querySelectorAll('#leaks table tr').length - 1,
        // At 1200 px nothing is wider than the window: no sideways scrolling, no image cut.
        scrollWidth: document.documentElement.scrollWidth,
        overflowing: [...document.querySelectorAll('img, svg')]
          .filter((e) => e.getBoundingClientRect().right > window.innerWidth + 0.5)
          .map((e) => e.getAttribute('alt') || e.getAttribute('class') || e.tagName),
      };
    });
    if (info.images.length === 0) problems.push('the page has no images');
    for (const i of info.images) {
      if (!i.complete || i.w <= 0 || i.h <= 0) problems.push(`image not decoded: ${i.alt} (${i.w}x${i.h})`);
    }
    if (info.budget < 1) problems.push('no budget chart');
    if (info.topview < 1) problems.push('no top view with probes');
    if (info.heatscale < 1) problems.push('no heat map scale');
    if (info.scrollWidth > 1200) problems.push(`the page is ${info.scrollWidth} px wide in a 1200 px window`);
    for (const e of info.overflowing) problems.push(`cut at the window's right edge: ${e}`);
    await page.screenshot({ path: shot, fullPage: true });
    console.log(JSON.stringify({ images: info.images.length, svgs: info.svgs, leak_rows: info.leakRows, screenshot: shot }));
  } finally {
    await browser.close();
  }
  if (problems.length) {
    for (const p of problems) console.error('FAIL: ' + p);
    process.exit(1);
  }
})().catch((e) => {
  console.error('FAIL: ' + (e && e.stack ? e.stack : e));
  process.exit(1);
});

// The surveyor's report (firmware/tools/survey_report) in Debian's Chromium,
// driven by playwright-core: opened from its file with no server, it loads
// with no console error, no failed request and no script error; every
// marker's image is there and decodes (our own PNG encoder, read by a
// browser); the map has its markers, the table its rows; the picture taken
// near a wall is on that wall's elevation, laid out inside it, and marked on
// the plan. Optionally keeps a screenshot.
//   node report_in_browser_test.cjs REPORT.html [SCREENSHOT.png]
//   (NODE_PATH: the node_modules holding playwright-core)
'use strict';
const path = require('path');
const { chromium } = require('playwright-core');

const report = path.resolve(process.argv[2]);
const screenshot = process.argv[3];
const failures = [];
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
}

async function main() {
  // Chromium as root in a closed network: no sandbox, no background connections.
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
    const errors = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
    page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} (${r.failure().errorText})`));
    const response = await page.goto('file://' + report, { waitUntil: 'load' });
    check(response === null || response.ok(), 'the report opens from its file');
    const facts = await page.evaluate(async () => {
      const markers = [...document.querySelectorAll('a.marker')];
      const wallMarkers = [...document.querySelectorAll('svg.wall a.wall-marker')];
      const images = [];
      for (const a of [...markers, ...wallMarkers]) {
        const img = new Image();
        img.src = a.getAttribute('href');
        let decoded = true;
        try { await img.decode(); } catch (e) { decoded = false; }
        images.push({ href: a.getAttribute('href'), decoded, width: img.naturalWidth, height: img.naturalHeight });
      }
      return {
        title: document.title,
        markers: markers.length,
        images,
        rows: document.querySelectorAll('table tr').length,
        svg: document.querySelectorAll('svg').length,
        walls: [...document.querySelectorAll('svg.wall')].map((w) => w.id),
        wallMarkers: wallMarkers.length,
        // Each wall footprint as the browser lays it out: a polygon of some size, inside its wall's picture.
        wallPolygons: [...document.querySelectorAll('svg.wall polygon.wall-footprint')].map((p) => {
          const b = p.getBBox();
          const svg = p.ownerSVGElement;
          return { w: b.width, h: b.height, inside: b.x >= 0 && b.y >= 0 && b.x + b.width <= svg.width.baseVal.value &&
                   b.y + b.height <= svg.height.baseVal.value };
        }),
        wallBars: document.querySelectorAll('#hold a.wall-seen line').length,
      };
    });
    check(facts.title.length > 0, `it has a title ("${facts.title}")`);
    check(facts.svg >= 1, 'the hold is drawn (an SVG)');
    check(facts.markers >= 1, `it has image markers (${facts.markers})`);
    for (const i of facts.images) {
      check(i.decoded && i.width > 0 && i.height > 0, `marker ${i.href} opens an image that decodes (${i.width} x ${i.height})`);
    }
    check(facts.walls.length >= 1, `a wall's elevation is drawn (${facts.walls.join(', ')})`);
    check(facts.wallMarkers >= 1 && facts.wallPolygons.length === facts.wallMarkers,
      `each image of a wall has its polygon there (${facts.wallMarkers})`);
    for (const p of facts.wallPolygons) {
      check(p.w > 1 && p.h > 1 && p.inside, `a wall footprint is laid out inside its wall (${p.w.toFixed(0)} x ${p.h.toFixed(0)} px)`);
    }
    check(facts.wallBars >= 1, `the plan marks where an image shows a wall (${facts.wallBars})`);
    check(facts.rows > facts.markers, `the captures' table has a row per image and a header (${facts.rows} rows)`);
    check(errors.length === 0, `no console error, script error or failed request${errors.length ? ': ' + errors.join('; ') : ''}`);
    if (screenshot) {
      await page.screenshot({ path: screenshot, fullPage: false });
      console.log(`screenshot: ${screenshot}`);
    }
  } catch (e) {
    check(false, e.message);
  } finally {
    await browser.close();
  }
  process.exit(failures.length ? 1 : 0);
}
main();

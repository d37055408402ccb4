// Opens hexflesh's report viewer in Debian's Chromium, headless, through Playwright (npm playwright-core):
// shared by the browser test (check_viewer.js) and the load benchmark (bench/viewer).
'use strict';
const { chromium } = require('playwright-core');

const chromiumPath = process.env.HEXFLESH_CHROMIUM || '/usr/bin/chromium';

// No GPU in CI or on a server: WebGL through SwiftShader, which Chromium uses only when told to.
async function launch() {
  return chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist', '--no-sandbox'],
  });
}

// Loads `url` in `page` and waits until every frame is in (or the viewer reports an error, or
// `timeoutMs` pass). Returns the viewer's status.
async function openViewer(page, url, timeoutMs = 120000) {
  await page.goto(url);
  await page.waitForFunction(() => window.hexfleshViewer && (window.hexfleshViewer.status.ready || window.hexfleshViewer.status.error),
                             null, { timeout: timeoutMs, polling: 50 });
  return page.evaluate(() => window.hexfleshViewer.status);
}

module.exports = { launch, openViewer, chromiumPath };

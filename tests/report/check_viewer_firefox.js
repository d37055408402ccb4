// The report viewer in Debian's Firefox ESR, headless, driven over WebDriver BiDi by Puppeteer's core
// (npm puppeteer-core; Playwright drives only its own patched Firefox builds):
//   node check_viewer_firefox.js FOLDER SHOTS
// opens FOLDER/viewer.html from file:// and from a local web server and checks that every frame loads,
// the canvas is drawn, the frame slider changes the picture and the time, and no console error or
// request outside the folder occurs. Prints one JSON line; exits 1 naming the first check that failed.
'use strict';
const fs = require('fs');
const path = require('path');
const puppeteer = require('puppeteer-core');
const { serveFolder, canvasStats, finish } = require('./viewer_page.js');

const firefoxPath = process.env.HEXFLESH_FIREFOX || '/usr/bin/firefox-esr';
const [folder, shots] = process.argv.slice(2).map((p) => path.resolve(p));
const found = {};
const failures = [];
function check(ok, message) { if (!ok) failures.push(message); return ok; }

const twoAnimationFrames = (page) =>
  page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));

// Opens `url`, waits for every frame, then checks the picture and the slider; `name` prefixes the
// failures and the screenshots.
async function checkPage(browser, url, name, allowed) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1000, height: 700 });
  const errors = [], requests = [];
  page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('request', (request) => requests.push(request.url()));
  await page.goto(url);
  await page.waitForFunction(() => window.hexfleshViewer && (window.hexfleshViewer.status.ready || window.hexfleshViewer.status.error),
                             { timeout: 120000, polling: 50 });
  const status = await page.evaluate(() => window.hexfleshViewer.status);
  await page.screenshot({ path: path.join(shots, name + '-loaded.png') });
  const result = { status };
  if (check(status.ready && !status.error, name + ': the viewer did not load: ' + status.error)) {
    const last = status.frameCount - 1;
    await page.evaluate(() => { window.hexfleshViewer.setColour('displacement'); window.hexfleshViewer.setFrame(0); });
    await twoAnimationFrames(page);
    const first = await canvasStats(page, 0);
    result.variance = first.variance;
    check(first.variance > 20, name + ': the canvas is blank (luminance variance ' + first.variance.toFixed(2) + ')');
    const timeBefore = await page.$eval('#time', (e) => e.textContent);
    // As a user drags the slider: its value set and its 'input' event fired.
    await page.$eval('#frame', (slider, last) => {
      slider.value = String(last);
      slider.dispatchEvent(new Event('input', { bubbles: true }));
    }, last);
    await twoAnimationFrames(page);
    const after = await canvasStats(page, 0);
    const timeAfter = await page.$eval('#time', (e) => e.textContent);
    result.slider = { timeBefore, timeAfter };
    check(first.hash !== after.hash, name + ': moving the frame slider does not change the picture');
    check(timeBefore !== timeAfter && /ms/.test(timeAfter), name + ': the slider does not change the time shown: ' + timeAfter);
    await page.screenshot({ path: path.join(shots, name + '-last.png') });
  }
  result.consoleErrors = errors;
  check(errors.length === 0, name + ': console errors: ' + errors.join(' | '));
  const outside = requests.filter((request) => !request.startsWith(allowed));
  result.requests = requests.length;
  check(outside.length === 0, name + ': requests outside the folder: ' + outside.join(' '));
  await page.close();
  return result;
}

async function main() {
  fs.mkdirSync(shots, { recursive: true });
  // No GPU in CI or on a server: Firefox's WebGL runs on the CPU (Mesa llvmpipe) once it may.
  const browser = await puppeteer.launch({
    browser: 'firefox',
    executablePath: firefoxPath,
    headless: !process.env.DISPLAY,
    extraPrefsFirefox: { 'webgl.force-enabled': true, 'webgl.disabled': false },
  });
  try {
    found.version = await browser.version();
    found.file = await checkPage(browser, 'file://' + path.join(folder, 'viewer.html'), 'file', 'file://' + folder + '/');

    const server = await serveFolder(folder);
    const origin = server.origin;
    found.served = await checkPage(browser, origin + '/viewer.html', 'served', origin + '/');
    check(found.served.status.framesLoaded === found.file.status.framesLoaded, 'from a web server not every frame loaded');
    server.close();
  } finally {
    await browser.close();
  }
}

finish(main, found, failures, shots, 'viewer check in Firefox');

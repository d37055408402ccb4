// The report viewer in a real browser (ReportSkinBlock.TheViewer… in ReportStageTest.cpp):
//   node check_viewer.js FOLDER SHOTS
// opens FOLDER/viewer.html from file:// and from a local web server, drives it and prints one JSON line
// of what it found. Exits 1 naming the first check that failed. Screenshots go into SHOTS.
'use strict';
const fs = require('fs');
const path = require('path');
const { launch, openViewer } = require('./viewer_browser.js');
const { serveFolder, canvasStats, finish } = require('./viewer_page.js');

const [folder, shots] = process.argv.slice(2).map((p) => path.resolve(p));
const found = {};
const failures = [];
function check(ok, message) { if (!ok) failures.push(message); return ok; }

// The colour around (x, y) in page pixels of panel `v`'s canvas.
async function colourAt(page, v, point) {
  return page.evaluate(({ v, point }) => {
    const canvas = document.querySelectorAll('.view canvas')[v];
    const rect = canvas.getBoundingClientRect();
    const sx = canvas.width / rect.width, sy = canvas.height / rect.height;
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const context = copy.getContext('2d');
    context.drawImage(canvas, 0, 0);
    const x = Math.round((point.x - rect.left) * sx), y = Math.round((point.y - rect.top) * sy);
    const data = context.getImageData(x - 1, y - 1, 3, 3).data;
    const rgb = [0, 0, 0];
    for (let i = 0; i < data.length; i += 4) for (let c = 0; c < 3; ++c) rgb[c] += data[i + c] / 9;
    return rgb;
  }, { v, point });
}

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

// The vertex that moves most at the last frame and one that does not move, both in view at both frames.
async function chooseVertices(page, last) {
  return page.evaluate((last) => {
    const viewer = window.hexfleshViewer, count = viewer.vertexCount(0);
    const inView = (vertex) => {
      for (const f of [0, last]) {
        viewer.setFrame(f);
        if (!viewer.projectVertex(0, vertex).inside) return false;
      }
      return true;
    };
    const moves = [];
    for (let vertex = 0; vertex < count; ++vertex) moves.push([viewer.vertexDisplacement(0, last, vertex), vertex]);
    moves.sort((a, b) => a[0] - b[0]);
    const top = moves[moves.length - 1][0];
    let moving = -1, still = -1;
    for (let i = moves.length - 1; i >= 0 && moving < 0; --i) if (inView(moves[i][1])) moving = moves[i][1];
    for (let i = 0; i < moves.length && still < 0 && moves[i][0] < 0.01 * top; ++i) if (inView(moves[i][1])) still = moves[i][1];
    return { moving, still, top, movingDisplacement: moving >= 0 ? viewer.vertexDisplacement(0, last, moving) : null,
             stillDisplacement: still >= 0 ? viewer.vertexDisplacement(0, last, still) : null };
  }, last);
}

async function main() {
  fs.mkdirSync(shots, { recursive: true });
  const browser = await launch();
  try {
    // From file://, as a user opens it from a file manager.
    const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    const errors = [], requests = [];
    page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
    page.on('pageerror', (error) => errors.push(error.message));
    page.on('request', (request) => requests.push(request.url()));
    const status = await openViewer(page, 'file://' + path.join(folder, 'viewer.html'));
    await page.screenshot({ path: path.join(shots, 'loaded.png') });
    found.status = status;
    if (!check(status.ready && !status.error, 'the viewer did not load: ' + status.error)) return;
    check(status.frameCount >= 2, 'fewer than two frames: ' + status.frameCount);
    const last = status.frameCount - 1;

    await page.evaluate(() => window.hexfleshViewer.setColour('displacement'));
    await page.evaluate(() => window.hexfleshViewer.setFrame(0));
    const first = await canvasStats(page, 0);
    found.variance = first.variance;
    check(first.variance > 20, 'the canvas is blank (luminance variance ' + first.variance.toFixed(2) + ')');
    await page.screenshot({ path: path.join(shots, 'frame-first.png') });

    const chosen = await chooseVertices(page, last);
    found.vertices = chosen;
    if (check(chosen.moving >= 0 && chosen.still >= 0, 'no moving or no still vertex in view: ' + JSON.stringify(chosen))) {
      const colours = {};
      for (const [name, f] of [['first', 0], ['last', last]]) {
        await page.evaluate((f) => window.hexfleshViewer.setFrame(f), f);
        for (const which of ['moving', 'still']) {
          const point = await page.evaluate(({ vertex }) => window.hexfleshViewer.projectVertex(0, vertex), { vertex: chosen[which] });
          colours[which + '-' + name] = await colourAt(page, 0, point);
        }
      }
      await page.screenshot({ path: path.join(shots, 'frame-last.png') });
      found.colours = colours;
      found.movingChange = distance(colours['moving-first'], colours['moving-last']);
      found.stillChange = distance(colours['still-first'], colours['still-last']);
      check(found.movingChange > 40, 'where the muscle contracted the picture hardly changes: ' + found.movingChange.toFixed(1));
      check(found.stillChange < 12, 'where nothing moves the picture changes: ' + found.stillChange.toFixed(1));
    }

    // The slider, as a user drags it.
    await page.evaluate(() => window.hexfleshViewer.setFrame(0));
    const before = await canvasStats(page, 0);
    const timeBefore = await page.textContent('#time');
    await page.fill('#frame', String(last));  // sets the range input's value and fires 'input'
    await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
    const after = await canvasStats(page, 0);
    const timeAfter = await page.textContent('#time');
    found.slider = { timeBefore, timeAfter };
    check(before.hash !== after.hash, 'moving the frame slider does not change the picture');
    check(timeBefore !== timeAfter && /ms/.test(timeAfter), 'the slider does not change the time shown: ' + timeAfter);
    await page.screenshot({ path: path.join(shots, 'slider-last.png') });

    // Two runs: one camera. Dragging over the first panel turns the second too, and a vertex shows at
    // the same place in both panels.
    if ((await page.evaluate(() => window.hexfleshViewer.views())) === 2) {
      const hashes = async () => [(await canvasStats(page, 0)).hash, (await canvasStats(page, 1)).hash];
      const start = await hashes();
      const box = await page.locator('.view canvas').first().boundingBox();
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.down();
      await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 8 });
      await page.mouse.up();
      await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
      const turned = await hashes();
      const places = await page.evaluate(() => {
        const viewer = window.hexfleshViewer, canvases = document.querySelectorAll('.view canvas');
        return [0, 1].map((v) => {
          const p = viewer.projectVertex(v, 0), rect = canvases[v].getBoundingClientRect();
          return [p.x - rect.left, p.y - rect.top];
        });
      });
      found.linkedCamera = start[0] !== turned[0] && start[1] !== turned[1] &&
                           Math.abs(places[0][0] - places[1][0]) < 0.5 && Math.abs(places[0][1] - places[1][1]) < 0.5;
      check(found.linkedCamera, 'the two panels do not share the camera: ' + JSON.stringify({ start, turned, places }));
      await page.screenshot({ path: path.join(shots, 'compare-turned.png') });
    }

    // Overlays: fibre glyphs and restricted nodes draw over the surface.
    await page.check('#nodes');
    await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
    const withNodes = await canvasStats(page, 0);
    check(withNodes.hash !== after.hash, 'showing the rigid and sliding nodes changes nothing');
    await page.screenshot({ path: path.join(shots, 'nodes.png') });

    found.consoleErrors = errors;
    check(errors.length === 0, 'console errors: ' + errors.join(' | '));
    const base = 'file://' + folder + '/';
    const outside = requests.filter((url) => !url.startsWith(base));
    found.requests = requests.length;
    check(outside.length === 0, 'requests outside the folder: ' + outside.join(' '));
    await page.close();

    // From a static web server with every other address cut off, as a group's web page serves it.
    const server = await serveFolder(folder);
    const origin = server.origin;
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    const blocked = [];
    await context.route('**/*', (route) => {
      if (route.request().url().startsWith(origin + '/')) return route.continue();
      blocked.push(route.request().url());
      return route.abort();
    });
    const served = await context.newPage();
    const servedErrors = [];
    served.on('console', (message) => { if (message.type() === 'error') servedErrors.push(message.text()); });
    served.on('pageerror', (error) => servedErrors.push(error.message));
    const servedStatus = await openViewer(served, origin + '/viewer.html');
    await served.screenshot({ path: path.join(shots, 'served.png') });
    found.served = servedStatus;
    check(servedStatus.ready && servedStatus.framesLoaded === status.framesLoaded, 'from a web server the viewer did not load every frame: ' + JSON.stringify(servedStatus));
    check(blocked.length === 0, 'from a web server it asks for addresses outside its folder: ' + blocked.join(' '));
    check(servedErrors.length === 0, 'console errors from a web server: ' + servedErrors.join(' | '));
    await context.close();
    server.close();
  } finally {
    await browser.close();
  }
}

finish(main, found, failures, shots, 'viewer check');

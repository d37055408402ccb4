// What both browser checks of the report viewer (check_viewer.js in Chromium, check_viewer_firefox.js in
// Firefox) need besides their browser: a static web server of the report folder, a canvas's
// statistics read in the page (page.evaluate has one signature in Playwright and Puppeteer), and the
// way a check reports and exits.
'use strict';
const fs = require('fs');
const http = require('http');
const path = require('path');

// Serves `folder` on 127.0.0.1 at a free port; resolves to { origin, close }.
async function serveFolder(folder) {
  const server = http.createServer((request, response) => {
    const file = path.join(folder, decodeURIComponent(new URL(request.url, 'http://x').pathname));
    if (!file.startsWith(folder) || !fs.existsSync(file) || fs.statSync(file).isDirectory()) {
      response.writeHead(404);
      response.end();
      return;
    }
    const type = file.endsWith('.html') ? 'text/html' : file.endsWith('.css') ? 'text/css' : 'text/javascript';
    response.writeHead(200, { 'Content-Type': type });
    fs.createReadStream(file).pipe(response);
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return { origin: 'http://127.0.0.1:' + server.address().port, close: () => server.close() };
}

// Luminance variance and a hash of panel `v`'s canvas.
async function canvasStats(page, v) {
  return page.evaluate((v) => {
    const canvas = document.querySelectorAll('.view canvas')[v];
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const context = copy.getContext('2d');
    context.drawImage(canvas, 0, 0);
    const data = context.getImageData(0, 0, copy.width, copy.height).data;
    let sum = 0, sumSquares = 0, hash = 2166136261;
    for (let i = 0; i < data.length; i += 4) {
      const y = 0.299 * data[i] + 0.587 * data[i + 1] + 0.114 * data[i + 2];
      sum += y;
      sumSquares += y * y;
      hash = Math.imul(hash ^ data[i] ^ (data[i + 1] << 8) ^ (data[i + 2] << 16), 16777619) >>> 0;
    }
    const n = data.length / 4;
    return { variance: sumSquares / n - (sum / n) * (sum / n), hash };
  }, v);
}

// Runs a check's `main`, prints what it `found` as one JSON line, and exits 1 naming the `failures`
// (or the error that stopped it); `what` names the check in the messages.
function finish(main, found, failures, shots, what) {
  main().then(() => {
    console.log(JSON.stringify(found));
    if (failures.length) {
      console.error(what + ' failed: ' + failures.join('; ') + ' (screenshots in ' + shots + ')');
      process.exit(1);
    }
  }, (error) => {
    console.log(JSON.stringify(found));
    console.error(what + ' could not run: ' + (error.stack || error));
    process.exit(1);
  });
}

module.exports = { serveFolder, canvasStats, finish };

// The report viewer's load time in headless Chromium (Debian's chromium through playwright-core, WebGL on
// SwiftShader, so on the CPU): bytes of the files it loads, and seconds from opening viewer.html from
// file:// to the first frame drawn and to every frame in; median of --runs fresh pages.
//
//   NODE_PATH=.node/node_modules node bench/viewer/bench_viewer_load.js work/forehead/report [--runs 3]
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { launch, openViewer } = require('../../tests/report/viewer_browser.js');

function filesUnder(folder) {
  return fs.readdirSync(folder, { withFileTypes: true }).flatMap((entry) => {
    const file = path.join(folder, entry.name);
    return entry.isDirectory() ? filesUnder(file) : [file];
  });
}

const median = (values) => [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)];

async function main() {
  const args = process.argv.slice(2);
  const folder = path.resolve(args[0] || '');
  const runsAt = args.indexOf('--runs'), runs = runsAt >= 0 ? Number(args[runsAt + 1]) : 3;
  if (!args[0] || !fs.existsSync(path.join(folder, 'viewer.html')) || !(runs >= 1)) {
    console.error('usage: bench_viewer_load.js REPORT_FOLDER [--runs N]: REPORT_FOLDER holds viewer.html (hexflesh-report)');
    process.exit(2);
  }
  const files = [path.join(folder, 'viewer.html'), ...filesUnder(path.join(folder, 'viewer'))];
  const bytes = files.reduce((sum, file) => sum + fs.statSync(file).size, 0);
  const browser = await launch();
  const version = browser.version();
  const first = [], all = [];
  let status;
  try {
    for (let r = 0; r < runs; ++r) {
      const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
      status = await openViewer(page, 'file://' + path.join(folder, 'viewer.html'));
      if (!status.ready) throw new Error('the viewer did not load: ' + status.error);
      first.push(status.firstFrameMs / 1000);
      all.push(status.allFramesMs / 1000);
      await page.close();
    }
  } finally {
    await browser.close();
  }
  const vertices = JSON.parse(fs.readFileSync(path.join(folder, 'viewer', 'a', 'run.js'), 'utf8')
                                .replace(/^HexfleshViewer\.addRun\(/, '').replace(/\);\s*$/, '')).vertices;
  console.log(`machine: ${os.cpus()[0].model}, ${os.cpus().length} cores, ${os.type()} ${os.release()}; ` +
              `chromium ${version} headless, SwiftShader WebGL`);
  console.log(`runs: ${runs}, median`);
  console.log('| vertices | frames | files MB | first frame s | all frames s |');
  console.log('| --- | --- | --- | --- | --- |');
  console.log(`| ${vertices} | ${status.frameCount} | ${(bytes / 1e6).toFixed(2)} | ${median(first).toFixed(2)} | ${median(all).toFixed(2)} |`);
}

main().catch((error) => { console.error('bench_viewer_load: ' + (error.stack || error)); process.exit(1); });

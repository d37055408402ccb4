// hexflesh's report viewer (docs/report.md, "Viewer"): the bound surfaces of one or two runs over all
// their frames, on three.js (the global THREE of viewer/three.js). The data come as scripts that call
// HexfleshViewer.addRun and HexfleshViewer.addFrame, because a page opened from file:// may load scripts
// from its folder but may not fetch files; viewer/runs.js names the runs and starts the loading.
(function () {
  'use strict';

  const runs = new Map();  // key → the run's data (run.js) and its frames as they arrive
  const views = [];        // one panel per run: renderer, scene, mesh
  const state = { frame: 0, colour: 'displacement', fibres: false, nodes: false, playing: false };
  const status = { ready: false, error: null, framesLoaded: 0, framesLoadedEverywhere: 0, frameCount: 0, bytesLoaded: 0, bytesTotal: 0,
                   firstFrameMs: null, allFramesMs: null };
  let camera = null, controls = null, renderQueued = false, displacementTop = 0;

  const $ = (id) => document.getElementById(id);

  // Moreland's cool-to-warm map at three stops (sRGB), as the report's pictures and the .glb colours use.
  const coolWarm = [[0.230, 0.299, 0.754], [0.865, 0.865, 0.865], [0.706, 0.016, 0.150]];
  // Tableau 10, the report's muscle colours.
  const palette = [[0.84, 0.15, 0.16], [0.12, 0.47, 0.71], [0.17, 0.63, 0.17], [1.00, 0.50, 0.05], [0.58, 0.40, 0.74],
                   [0.55, 0.34, 0.29], [0.89, 0.47, 0.76], [0.09, 0.75, 0.81], [0.74, 0.74, 0.13], [0.50, 0.50, 0.50]];
  const skinColour = [0.91, 0.72, 0.62];

  // Colours as three.js renders them: sRGB inputs converted to its linear working space.
  function linear(rgb) { return new THREE.Color().setRGB(rgb[0], rgb[1], rgb[2], THREE.SRGBColorSpace); }
  let colourTable = null;  // made once three.js is known to be there
  function makeColourTable() {
    const table = new Float32Array(256 * 3);
    for (let i = 0; i < 256; ++i) {
      const t = (i / 255) * 2, lower = Math.min(Math.floor(t), 1), f = t - lower;
      const c = linear([0, 1, 2].map((k) => coolWarm[lower][k] + f * (coolWarm[lower + 1][k] - coolWarm[lower][k])));
      table.set([c.r, c.g, c.b], 3 * i);
    }
    return table;
  }

  function bytesOf(base64) {
    const text = atob(base64), bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
    return bytes.buffer;
  }

  function fail(message) {
    status.error = message;
    $('progress').classList.remove('done');
    $('progress-text').textContent = message;
    $('progress-text').classList.add('error');
    console.error('hexflesh viewer: ' + message);
  }

  function loadScript(src) {
    return new Promise((resolve, reject) => {
      const script = document.createElement('script');
      script.src = src;
      script.onload = () => resolve();
      script.onerror = () => reject(new Error('could not load ' + src + ': the report folder is incomplete; run hexflesh-report again'));
      document.body.appendChild(script);
    });
  }

  function addRun(data) {
    data.frames = new Array(data.frameTimes.length).fill(null);
    data.restPositions = new Float32Array(bytesOf(data.rest));
    data.triangleIndex = new Uint32Array(bytesOf(data.triangles));
    runs.set(data.key, data);
  }

  function addFrame(key, index, positions, stress) {
    const run = runs.get(key);
    const frame = { positions: new Uint16Array(bytesOf(positions)), stress: new Uint16Array(bytesOf(stress)) };
    // The largest displacement of any vertex so far sets the scale of every panel.
    const rest = run.restPositions, lo = run.box.lo, step = run.box.step;
    for (let i = 0; i < rest.length; i += 3) {
      const dx = lo[0] + frame.positions[i] * step[0] - rest[i], dy = lo[1] + frame.positions[i + 1] * step[1] - rest[i + 1],
            dz = lo[2] + frame.positions[i + 2] * step[2] - rest[i + 2];
      displacementTop = Math.max(displacementTop, Math.sqrt(dx * dx + dy * dy + dz * dz));
    }
    run.frames[index] = frame;
  }

  function unionBox() {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const run of runs.values())
      for (let a = 0; a < 3; ++a) { lo[a] = Math.min(lo[a], run.box.lo[a]); hi[a] = Math.max(hi[a], run.box.hi[a]); }
    return { lo, hi };
  }

  function makeView(run, container) {
    const panel = document.createElement('div');
    panel.className = 'view';
    const canvas = document.createElement('canvas');
    const label = document.createElement('div');
    label.className = 'label';
    label.textContent = run.label;
    panel.append(canvas, label);
    container.appendChild(panel);
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f4f6);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x505060, 1.4));
    const light = new THREE.DirectionalLight(0xffffff, 2.2);
    scene.add(light, light.target);

    const geometry = new THREE.BufferGeometry();
    const positions = new Float32Array(run.restPositions);
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(positions.length), 3));
    geometry.setIndex(new THREE.BufferAttribute(run.triangleIndex, 1));
    geometry.computeVertexNormals();
    const material = new THREE.MeshStandardMaterial({ vertexColors: true, side: THREE.DoubleSide, roughness: 0.75, metalness: 0 });
    const mesh = new THREE.Mesh(geometry, material);
    mesh.frustumCulled = false;
    scene.add(mesh);

    const fibres = fibreLines(run);
    const nodes = new THREE.Group();
    nodes.add(nodePoints(run.rigidNodes, [0.25, 0.35, 0.55]), nodePoints(run.slidingNodes, [1.0, 0.55, 0.1]));
    scene.add(fibres, nodes);
    return { run, panel, canvas, renderer, scene, light, geometry, positions, material, fibres, nodes };
  }

  function fibreLines(run) {
    const ends = new Float32Array(bytesOf(run.fibres.ends)), muscle = new Uint8Array(bytesOf(run.fibres.muscle));
    const colours = new Float32Array(ends.length);
    for (let g = 0; g < muscle.length; ++g) {
      const c = linear(palette[muscle[g] % palette.length]);
      colours.set([c.r, c.g, c.b, c.r, c.g, c.b], 6 * g);
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(ends, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    const lines = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ vertexColors: true, depthTest: false }));
    lines.renderOrder = 1;
    lines.visible = false;
    return lines;
  }

  function nodePoints(nodes, rgb) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(bytesOf(nodes.positions)), 3));
    const points = new THREE.Points(geometry, new THREE.PointsMaterial({ color: linear(rgb), size: 3, sizeAttenuation: false }));
    points.visible = false;
    return points;
  }

  function frameOf(run, f) { return Math.min(f, run.frameTimes.length - 1); }

  function applyFrame(view) {
    const run = view.run, frame = run.frames[frameOf(run, state.frame)];
    if (!frame) return;
    const p = view.positions, q = frame.positions, lo = run.box.lo, step = run.box.step;
    for (let i = 0; i < p.length; i += 3) {
      p[i] = lo[0] + q[i] * step[0];
      p[i + 1] = lo[1] + q[i + 1] * step[1];
      p[i + 2] = lo[2] + q[i + 2] * step[2];
    }
    view.geometry.attributes.position.needsUpdate = true;
    view.geometry.computeVertexNormals();
    applyColours(view, frame);
  }

  function stressTop() {
    let top = 0;
    for (const run of runs.values()) top = Math.max(top, run.stress.scaleTop);
    return top > 0 ? top : 1e-6;
  }

  function applyColours(view, frame) {
    const skin = state.colour === 'skin';
    if (view.material.vertexColors === skin) {
      view.material.vertexColors = !skin;
      view.material.needsUpdate = true;
    }
    view.material.color = skin ? linear(skinColour) : new THREE.Color(1, 1, 1);
    if (skin) return;
    const colours = view.geometry.attributes.color.array, rest = view.run.restPositions, p = view.positions;
    const stressScale = view.run.stress.max / 65535, top = state.colour === 'stress' ? stressTop() : displacementTop;
    for (let v = 0; v < rest.length / 3; ++v) {
      let value;
      if (state.colour === 'stress') {
        value = frame.stress[v] * stressScale;
      } else {
        const dx = p[3 * v] - rest[3 * v], dy = p[3 * v + 1] - rest[3 * v + 1], dz = p[3 * v + 2] - rest[3 * v + 2];
        value = Math.sqrt(dx * dx + dy * dy + dz * dz);
      }
      const i = top > 0 ? Math.round(Math.min(Math.max(value / top, 0), 1) * 255) : 0;
      colours[3 * v] = colourTable[3 * i];
      colours[3 * v + 1] = colourTable[3 * i + 1];
      colours[3 * v + 2] = colourTable[3 * i + 2];
    }
    view.geometry.attributes.color.needsUpdate = true;
  }

  function showLegend() {
    const legend = $('legend');
    legend.classList.toggle('skin', state.colour === 'skin');
    $('legend-low').textContent = '0';
    $('legend-high').textContent = state.colour === 'stress' ? stressTop().toPrecision(3) + ' MPa (von Mises)'
                                                             : displacementTop.toPrecision(3) + ' mm (displacement)';
  }

  function showTime() {
    const times = views.map((view) => view.run.frameTimes[frameOf(view.run, state.frame)]);
    const same = times.every((t) => t === times[0]);
    const text = same ? 't = ' + times[0].toFixed(3) + ' ms'
                      : views.map((view, i) => view.run.key + ': ' + times[i].toFixed(3) + ' ms').join(', ');
    $('time').textContent = text + ' (frame ' + state.frame + ' of ' + (status.frameCount - 1) + ')';
  }

  function show() {
    for (const view of views) applyFrame(view);
    showTime();
    showLegend();
    render();
  }

  function resize() {
    for (const view of views) {
      const w = view.panel.clientWidth || 1, h = view.panel.clientHeight || 1;
      view.renderer.setSize(w, h, false);
      camera.aspect = w / h;
    }
    camera.updateProjectionMatrix();
  }

  function renderNow() {
    renderQueued = false;
    for (const view of views) {
      view.light.position.copy(camera.position);
      view.light.target.position.copy(controls.target);
      view.fibres.visible = state.fibres;
      view.nodes.visible = state.nodes;
      for (const points of view.nodes.children) points.visible = state.nodes;
      view.renderer.render(view.scene, camera);
    }
  }

  function render() {
    if (renderQueued) return;
    renderQueued = true;
    requestAnimationFrame(renderNow);
  }

  function setFrame(f) {
    state.frame = Math.max(0, Math.min(f, status.framesLoadedEverywhere - 1));
    $('frame').value = state.frame;
    show();
  }

  function play() {
    state.playing = !state.playing;
    $('play').textContent = state.playing ? 'Pause' : 'Play';
    let last = performance.now();
    const tick = (now) => {
      if (!state.playing) return;
      if (now - last > 125) {  // 8 frames per second
        last = now;
        setFrame(state.frame + 1 < status.framesLoadedEverywhere ? state.frame + 1 : 0);
      }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  function setUp(towardsCamera, up) {
    const container = $('views');
    for (const run of runs.values()) views.push(makeView(run, container));
    document.title = 'hexflesh viewer: ' + views.map((view) => view.run.label).join(' | ');
    $('title').textContent = views.length > 1 ? 'hexflesh: two runs, one camera' : 'hexflesh: ' + views[0].run.label;
    const box = unionBox();
    const centre = new THREE.Vector3().fromArray(box.lo).add(new THREE.Vector3().fromArray(box.hi)).multiplyScalar(0.5);
    const radius = Math.max(new THREE.Vector3().fromArray(box.hi).distanceTo(new THREE.Vector3().fromArray(box.lo)) / 2, 1e-3);
    camera = new THREE.PerspectiveCamera(35, 1, radius / 100, radius * 40);
    camera.up.fromArray(up);
    camera.position.copy(centre).addScaledVector(new THREE.Vector3().fromArray(towardsCamera).normalize(), radius * 3.2);
    // One camera for every panel, driven from their common parent: turning one turns both.
    controls = new THREE.OrbitControls(camera, container);
    controls.target.copy(centre);
    controls.update();
    controls.addEventListener('change', render);
    window.addEventListener('resize', () => { resize(); render(); });
    resize();

    $('frame').addEventListener('input', (event) => setFrame(Number(event.target.value)));
    $('play').addEventListener('click', play);
    $('colour').addEventListener('change', (event) => { state.colour = event.target.value; show(); });
    $('fibres').addEventListener('change', (event) => { state.fibres = event.target.checked; render(); });
    $('nodes').addEventListener('change', (event) => { state.nodes = event.target.checked; render(); });
    $('fibres').disabled = views.every((view) => view.run.fibres.count === 0);
    $('nodes').disabled = views.every((view) => view.run.rigidNodes.count + view.run.slidingNodes.count === 0);
  }

  function showProgress(text) {
    const share = status.bytesTotal > 0 ? status.bytesLoaded / status.bytesTotal : 0;
    $('progress-fill').style.width = (100 * share).toFixed(1) + '%';
    $('progress-text').textContent = text;
  }

  async function open(keys, view) {
    try {
      if (typeof THREE === 'undefined') throw new Error('viewer/three.js did not load: the report folder is incomplete; run hexflesh-report again');
      colourTable = makeColourTable();
      for (const key of keys) await loadScript('viewer/' + key + '/run.js');
      const ordered = keys.map((key) => runs.get(key));
      status.frameCount = Math.max(...ordered.map((run) => run.frameTimes.length));
      status.bytesTotal = ordered.reduce((sum, run) => sum + run.frameBytes.reduce((a, b) => a + b, 0), 0);
      status.framesLoadedEverywhere = 0;
      try {
        setUp(view.towardsCamera, view.up);
      } catch (error) {
        throw new Error('WebGL is not available in this browser (' + error.message + ')');
      }
      // Frame by frame across the runs, so that the first picture comes as soon as every run has its first frame.
      for (let f = 0; f < status.frameCount; ++f) {
        for (const run of ordered) {
          if (f >= run.frameTimes.length) continue;
          await loadScript('viewer/' + run.key + '/frame-' + String(f).padStart(5, '0') + '.js');
          status.framesLoaded += 1;
          status.bytesLoaded += run.frameBytes[f];
          showProgress('loading frame ' + (f + 1) + ' of ' + status.frameCount + ' (' +
                       (status.bytesLoaded / 1e6).toFixed(1) + ' of ' + (status.bytesTotal / 1e6).toFixed(1) + ' MB)');
        }
        status.framesLoadedEverywhere = f + 1;
        $('frame').max = f;
        if (f === 0) {
          $('frame').disabled = false;
          $('play').disabled = false;
          show();
          renderNow();
          status.firstFrameMs = performance.now();
        } else {
          showTime();
          showLegend();
        }
      }
      status.allFramesMs = performance.now();
      status.ready = true;
      show();
      $('progress').classList.add('done');
    } catch (error) {
      fail(error.message);
    }
  }

  window.HexfleshViewer = { addRun, addFrame, open };

  // For scripts that drive the page (the browser test, the load benchmark) and for the console.
  window.hexfleshViewer = {
    status,
    views: () => views.length,
    vertexCount: (v) => views[v].run.vertices,
    setFrame: (f) => { setFrame(f); renderNow(); },
    setColour: (mode) => { $('colour').value = mode; state.colour = mode; show(); renderNow(); },
    setOverlays: (fibres, nodes) => {
      $('fibres').checked = state.fibres = fibres;
      $('nodes').checked = state.nodes = nodes;
      renderNow();
    },
    renderNow: () => renderNow(),
    // The displacement of vertex `vertex` of panel `v` at frame `f`, mm.
    vertexDisplacement: (v, f, vertex) => {
      const run = views[v].run, q = run.frames[frameOf(run, f)].positions, rest = run.restPositions, lo = run.box.lo, step = run.box.step;
      let sum = 0;
      for (let a = 0; a < 3; ++a) { const d = lo[a] + q[3 * vertex + a] * step[a] - rest[3 * vertex + a]; sum += d * d; }
      return Math.sqrt(sum);
    },
    // Where vertex `vertex` of panel `v` shows now, in the page's CSS pixels, and whether it is in view.
    projectVertex: (v, vertex) => {
      const view = views[v], p = view.positions;
      const ndc = new THREE.Vector3(p[3 * vertex], p[3 * vertex + 1], p[3 * vertex + 2]).project(camera);
      const rect = view.canvas.getBoundingClientRect();
      return { x: rect.left + (ndc.x + 1) / 2 * rect.width, y: rect.top + (1 - ndc.y) / 2 * rect.height,
               inside: Math.abs(ndc.x) < 1 && Math.abs(ndc.y) < 1 && Math.abs(ndc.z) < 1 };
    },
  };
})();

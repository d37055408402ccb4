// The part of three.js (npm package three) that the report viewer uses, bundled by stages/report/CMakeLists.txt
// with esbuild into one classic script that defines the global THREE: a page opened from file:// may run
// classic scripts beside it but not ES modules.
export * from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

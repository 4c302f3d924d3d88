// Everything the viewer takes from three.js, bundled into one offline ES module.
export * from "three";
export { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

// The parts of three.js the view page uses, bundled by build.sh into one classic script that
// sets `window.THREE` (a classic script runs from file:// where ES module imports would not).
export {
  AmbientLight, BoxGeometry, BufferAttribute, BufferGeometry, CanvasTexture, Color,
  CylinderGeometry, DataTexture, DirectionalLight, DoubleSide, EdgesGeometry, Float32BufferAttribute,
  Group, Line, LineBasicMaterial, LineDashedMaterial, LineSegments, Mesh, MeshBasicMaterial,
  MeshLambertMaterial, NearestFilter, PerspectiveCamera, PlaneGeometry, Quaternion, Raycaster,
  RGBAFormat, Scene, SphereGeometry, Sprite, SpriteMaterial, SRGBColorSpace, Vector2, Vector3,
  WebGLRenderer, GridHelper, Box3
} from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

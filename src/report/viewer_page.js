// The viewer's page script: a module given THREE and OrbitControls (loaded from the embedded
// sources by the loader in the page) and the run's data (#data). It reports into #status and
// the document title ("ndtslam view: ready" or "ndtslam view: error: ..."), which the tests read.
export async function start(THREE, OrbitControls) {
  const data = JSON.parse(document.getElementById('data').textContent);
  const status = document.getElementById('status');
  const say = (text) => { status.textContent = text; };
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x101418);
  const camera = new THREE.PerspectiveCamera(50, innerWidth / innerHeight, 0.5, 20000);
  camera.up.set(0, 0, 1);  // the run's frame: z up
  const renderer = new THREE.WebGLRenderer({antialias: false, preserveDrawingBuffer: true});
  renderer.setSize(innerWidth, innerHeight);
  renderer.setPixelRatio(1);
  document.body.appendChild(renderer.domElement);
  const controls = new OrbitControls(camera, renderer.domElement);

  const poses = data.poses;  // [t, x, y, z, radius95, reliable, degenerate, error or null, keyframe]
  const origin = new THREE.Vector3(...data.origin);
  const local = (x, y, z) => new THREE.Vector3(x - origin.x, y - origin.y, z - origin.z);
  const ramp = (u) => new THREE.Color().setHSL(0.33 * (1 - Math.min(Math.max(u, 0), 1)), 1, 0.5);

  if (data.map_b64.length > 0) {
    const buffer = await (await fetch('data:application/octet-stream;base64,' + data.map_b64)).arrayBuffer();
    // Height colours from a 256-entry table: one lookup a point, no object per point.
    const [z0, z1] = data.map_z_range;
    const table = new Uint8Array(3 * 256), c = new THREE.Color();
    for (let k = 0; k < 256; ++k) {
      c.setHSL(0.66 * (1 - k / 255), 0.7, 0.55);
      table[3 * k] = 255 * c.r; table[3 * k + 1] = 255 * c.g; table[3 * k + 2] = 255 * c.b;
    }
    const material = new THREE.PointsMaterial({size: 2, sizeAttenuation: false, vertexColors: true});
    const scale = 255 / Math.max(z1 - z0, 1e-6);
    let first = 0;
    for (const tile of data.map_tiles) {
      // uint16 per axis within the tile's box: the Points object's offset and scale undo it.
      const q = new Uint16Array(buffer, 2 * first, 3 * tile.points);
      first += 3 * tile.points;
      const colors = new Uint8Array(q.length), zs = tile.scale[2] / 65535;
      for (let i = 0; i < q.length; i += 3) {
        const k = 3 * Math.min(255, Math.max(0, Math.round((tile.offset[2] + q[i + 2] * zs - z0) * scale)));
        colors[i] = table[k]; colors[i + 1] = table[k + 1]; colors[i + 2] = table[k + 2];
      }
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(q, 3, true));
      geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3, true));
      const points = new THREE.Points(geometry, material);
      points.position.set(...tile.offset);
      points.scale.set(...tile.scale);
      scene.add(points);
    }
  }
  performance.mark('map');
  const maxError = Math.max(1e-6, ...poses.map((p) => p[7] ?? 0));
  const trackColor = (p) => p[7] !== null ? ramp(p[7] / maxError) : (p[5] ? new THREE.Color(0x00ff66) : new THREE.Color(0xff2020));
  const line = (points, colors, material) => {
    const g = new THREE.BufferGeometry().setFromPoints(points);
    if (colors) g.setAttribute('color', new THREE.Float32BufferAttribute(colors.flatMap((c) => [c.r, c.g, c.b]), 3));
    return new THREE.Line(g, material);
  };
  const track = poses.map((p) => local(p[1], p[2], p[3]));
  scene.add(line(track, poses.map(trackColor), new THREE.LineBasicMaterial({vertexColors: true})));
  const dots = new THREE.BufferGeometry().setFromPoints(track);  // lines are one pixel wide in WebGL
  dots.setAttribute('color', new THREE.Float32BufferAttribute(poses.flatMap((p) => trackColor(p).toArray()), 3));
  scene.add(new THREE.Points(dots, new THREE.PointsMaterial({size: 6, sizeAttenuation: false, vertexColors: true})));
  if (data.truth.length > 0)
    scene.add(line(data.truth.map((q) => local(...q)), null, new THREE.LineBasicMaterial({color: 0xffffff})));
  if (data.loops.length > 0) {
    const g = new THREE.BufferGeometry().setFromPoints(data.loops.flatMap(([a, b]) => [local(...a), local(...b)]));
    scene.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({color: 0xff00ff})));
  }
  // The 95 % radius as a disc outline at every k-th pose; marked scans as larger points.
  const every = Math.max(1, Math.ceil(poses.length / 200));
  for (let i = 0; i < poses.length; i += every) {
    const r = poses[i][4];
    if (!(r > 0)) continue;
    const ring = new THREE.EllipseCurve(0, 0, r, r).getPoints(48).map((q) => new THREE.Vector3(q.x, q.y, 0));
    const circle = line(ring, null, new THREE.LineBasicMaterial({color: 0x33ccff, transparent: true, opacity: 0.6}));
    circle.position.copy(track[i]);
    scene.add(circle);
  }
  // Keyframes (the graph's nodes, whose scans make the map): a white ring around their dot,
  // drawn first so that the dot of size 6 covers its middle.
  const keyframes = track.filter((_, i) => poses[i][8]);
  if (keyframes.length > 0) {
    const kf = new THREE.Points(new THREE.BufferGeometry().setFromPoints(keyframes),
                                new THREE.PointsMaterial({size: 9, sizeAttenuation: false, color: 0xffffff}));
    kf.renderOrder = -1;
    scene.add(kf);
  }
  const marked = poses.map((p, i) => [p, i]).filter(([p]) => !p[5] || p[6]);
  if (marked.length > 0) {
    const g = new THREE.BufferGeometry().setFromPoints(marked.map(([, i]) => track[i]));
    g.setAttribute('color', new THREE.Float32BufferAttribute(marked.flatMap(([p]) => p[5] ? [1, 0.6, 0] : [1, 0, 0]), 3));
    scene.add(new THREE.Points(g, new THREE.PointsMaterial({size: 9, sizeAttenuation: false, vertexColors: true})));
  }
  // The start: an unlit marker of a colour nothing else has (the tests look for it).
  const start = new THREE.Mesh(new THREE.SphereGeometry(1.0, 16, 8), new THREE.MeshBasicMaterial({color: 0xff00ff}));
  start.position.copy(track[0]);
  scene.add(start);

  const box = new THREE.Box3().setFromPoints(track);
  const center = box.getCenter(new THREE.Vector3());
  const span = Math.max(box.getSize(new THREE.Vector3()).length(), 20);
  const topView = () => { camera.position.set(center.x, center.y, center.z + 1.5 * span); controls.target.copy(center); };
  const orbitView = () => { camera.position.set(center.x - span, center.y - span, center.z + span); controls.target.copy(center); };
  let follow = -1;
  const views = {top: topView, orbit: orbitView, follow: () => { follow = 0; }};
  for (const [name, act] of Object.entries(views))
    document.getElementById('view-' + name).onclick = () => { follow = -1; act(); controls.update(); };
  // #camera=x,y,z,tx,ty,tz (in the run's frame): a known camera, for the tests.
  const hash = new URLSearchParams(location.hash.slice(1));
  if (hash.has('camera')) {
    const v = hash.get('camera').split(',').map(Number);
    camera.position.copy(local(v[0], v[1], v[2]));
    controls.target.copy(local(v[3], v[4], v[5]));
  } else if (hash.get('view') === 'top') topView(); else orbitView();
  controls.update();

  // A click on the trajectory: the nearest pose's time, error, radius and verdict.
  const picker = new THREE.Raycaster();
  picker.params.Points.threshold = 1.5;
  const pickable = new THREE.Points(new THREE.BufferGeometry().setFromPoints(track), new THREE.PointsMaterial({visible: false}));
  scene.add(pickable);
  renderer.domElement.addEventListener('click', (e) => {
    picker.setFromCamera(new THREE.Vector2(2 * e.clientX / innerWidth - 1, 1 - 2 * e.clientY / innerHeight), camera);
    const hit = picker.intersectObject(pickable)[0];
    if (!hit) return;
    const p = poses[hit.index];
    document.getElementById('info').textContent = `t ${p[0].toFixed(2)} s, 3D error ` +
      (p[7] === null ? 'n/a' : p[7].toFixed(3) + ' m') + `, radius95 ${p[4].toFixed(2)} m, ` +
      (p[5] ? 'reliable' : 'not reliable') + (p[6] ? ', degenerate' : '') + (p[8] ? ', keyframe' : '');
  });
  addEventListener('resize', () => {
    camera.aspect = innerWidth / innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(innerWidth, innerHeight);
  });
  // Following: 25 m behind and 12 m above the pose, looking 10 m ahead along the way to the
  // pose 10 later; while the car stands (under 0.5 m to go), along the last heading.
  const heading = new THREE.Vector3(1, 0, 0);
  renderer.setAnimationLoop(() => {
    if (follow >= 0) {
      const i = Math.min(Math.floor(follow), track.length - 1), j = Math.min(i + 10, track.length - 1);
      const ahead = track[j].clone().sub(track[i]).setZ(0);
      if (ahead.length() > 0.5) heading.copy(ahead.normalize());
      camera.position.copy(track[i]).addScaledVector(heading, -25).add(new THREE.Vector3(0, 0, 12));
      controls.target.copy(track[i]).addScaledVector(heading, 10);
      follow = i + 1 < track.length ? follow + 0.5 : -1;
    }
    controls.update();
    renderer.render(scene, camera);
  });
  window.ndtslamView = {camera, target: controls.target, following: () => follow};  // for the tests
  renderer.render(scene, camera);  // the first frame, before the page says it is ready
  say(data.notes.join('\n'));
  const at = (name) => performance.getEntriesByName(name)[0].startTime, now = performance.now();
  document.getElementById('timing').textContent = `ready ${Math.round(now)} ms after the page opened ` +
    `(three.js ${Math.round(at('three'))}, map ${Math.round(at('map') - at('three'))}, ` +
    `scene and first frame ${Math.round(now - at('map'))} ms)`;
  document.title = 'ndtslam view: ready';
}

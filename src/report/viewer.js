// symflow's interactive view: plain WebGL, no framework, nothing fetched. The page loads the
// item's data script first (window.SYMFLOW_ITEM = {positions, faces, view, symmetries}); it
// starts from the renders' side view, coloured as they are (a point and its image share a
// colour: the midpoint of the two in the bounding box as RGB; grey outside the region, dark
// on the fixed set). Drag to rotate, wheel to zoom, click a vertex to mark it (red) and its
// image under the chosen symmetry (blue); `#pick=V&sym=ID` in the address does the same on
// load. Sets document.body.dataset.viewer to "drawn" after the first frame.
(function () {
  const item = window.SYMFLOW_ITEM, canvas = document.getElementById('view');
  if (!item || !canvas) return;
  const gl = canvas.getContext('webgl', { preserveDrawingBuffer: true });
  if (!gl) { canvas.replaceWith('WebGL is not available in this browser.'); return; }
  const P = item.positions, F = item.faces, n = P.length / 3;
  // Centre and scale into the unit sphere.
  let c = [0, 0, 0], r = 0;
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) c[k] += P[3 * i + k] / n;
  for (let i = 0; i < n; i++) r = Math.max(r, Math.hypot(P[3 * i] - c[0], P[3 * i + 1] - c[1], P[3 * i + 2] - c[2]));
  // The renders' side view as the starting frame: x right, y up, z towards the eye.
  const d = item.view.dir, u = item.view.up, nd = Math.hypot(...d) || 1, nu = Math.hypot(...u) || 1;
  const D = d.map(x => x / nd), Up = u.map(x => x / nu);
  const R = [D[1] * Up[2] - D[2] * Up[1], D[2] * Up[0] - D[0] * Up[2], D[0] * Up[1] - D[1] * Up[0]];
  const nr = Math.hypot(...R) || 1, B = [R.map(x => x / nr), Up, D.map(x => -x)];
  const pos = new Float32Array(3 * n), nor = new Float32Array(3 * n), col = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++)
    pos[3 * i + k] = B[k].reduce((s, b, j) => s + b * (P[3 * i + j] - c[j]), 0) / (r || 1);
  // The report's colouring of one symmetry (src/report/colour.rs), from the file's positions.
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < P.length; i++) { lo[i % 3] = Math.min(lo[i % 3], P[i]); hi[i % 3] = Math.max(hi[i % 3], P[i]); }
  const ext = [0, 1, 2].map(k => Math.max(hi[k] - lo[k], 1e-300)), diag = Math.hypot(...ext);
  const colour = map => {
    for (let v = 0; v < n; v++) {
      const t = map[v];
      let rgb = [190, 190, 190];
      if (t >= 0) {
        const dd = Math.hypot(P[3 * v] - P[3 * t], P[3 * v + 1] - P[3 * t + 1], P[3 * v + 2] - P[3 * t + 2]);
        rgb = dd <= 0.01 * diag ? [25, 25, 25] : [0, 1, 2].map(k =>
          40 + 200 * Math.min(1, Math.max(0, ((P[3 * v + k] + P[3 * t + k]) * 0.5 - lo[k]) / ext[k])));
      }
      for (let k = 0; k < 3; k++) col[3 * v + k] = rgb[k] / 255;
    }
  };
  for (let f = 0; f < F.length; f += 3) {
    const [a, b, d] = [F[f], F[f + 1], F[f + 2]];
    const u = [0, 1, 2].map(k => pos[3 * b + k] - pos[3 * a + k]), v = [0, 1, 2].map(k => pos[3 * d + k] - pos[3 * a + k]);
    const w = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    for (const x of [a, b, d]) for (let k = 0; k < 3; k++) nor[3 * x + k] += w[k];
  }
  const big = n > 65535 && gl.getExtension('OES_element_index_uint');
  const idx = big || n <= 65535 ? (big ? new Uint32Array(F) : new Uint16Array(F)) : null;
  if (!idx) { canvas.replaceWith('This mesh has too many vertices for this browser\'s WebGL.'); return; }
  const sh = (type, src) => { const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s); return s; };
  const prog = gl.createProgram();
  gl.attachShader(prog, sh(gl.VERTEX_SHADER, 'attribute vec3 p,q,k;uniform mat4 m;uniform float s;varying float l;varying vec3 c;' +
    'void main(){gl_Position=m*vec4(p,1.);gl_PointSize=s;vec3 w=normalize((m*vec4(q,0.)).xyz+1e-9);l=.35+.65*abs(w.z);c=k;}'));
  gl.attachShader(prog, sh(gl.FRAGMENT_SHADER, 'precision mediump float;uniform vec3 col;uniform float own;varying float l;varying vec3 c;' +
    'void main(){gl_FragColor=vec4(mix(col,c*l,own),1.);}'));
  gl.linkProgram(prog); gl.useProgram(prog);
  const buf = (data, attr) => { const b = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, b); gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    const loc = gl.getAttribLocation(prog, attr); gl.enableVertexAttribArray(loc); gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0); };
  buf(pos, 'p'); buf(nor, 'q');
  const cb = gl.createBuffer(), kloc = gl.getAttribLocation(prog, 'k');
  const recolour = () => {
    const sym = current();
    colour(sym ? sym.map : new Array(n).fill(-1));
    gl.bindBuffer(gl.ARRAY_BUFFER, cb); gl.bufferData(gl.ARRAY_BUFFER, col, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(kloc); gl.vertexAttribPointer(kloc, 3, gl.FLOAT, false, 0, 0);
  };
  const ib = gl.createBuffer(); gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib); gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
  const U = name => gl.getUniformLocation(prog, name);
  let yaw = 0, pitch = 0, zoom = 1, picked = null;
  const select = document.getElementById('sym'), label = document.getElementById('pick');
  item.symmetries.forEach(s => { const o = document.createElement('option'); o.value = s.id; o.textContent = 'symmetry ' + s.id + ' (' + s.kind + ')'; select && select.appendChild(o); });
  const current = () => item.symmetries.find(s => String(s.id) === (select ? select.value : String((item.symmetries[0] || {}).id)));
  recolour();
  const matrix = () => {
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch), z = 0.9 * zoom, a = canvas.height / canvas.width;
    // Column-major scale · Rx(pitch) · Ry(yaw); clip z = −view z / 2 (nearer is smaller).
    return new Float32Array([z * a * cy, z * sp * sy, 0.5 * cp * sy, 0, 0, z * cp, -0.5 * sp, 0, z * a * sy, -z * sp * cy, -0.5 * cp * cy, 0, 0, 0, 0, 1]);
  };
  const draw = () => {
    gl.viewport(0, 0, canvas.width, canvas.height); gl.clearColor(1, 1, 1, 1); gl.enable(gl.DEPTH_TEST);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.uniformMatrix4fv(U('m'), false, matrix()); gl.uniform1f(U('s'), 1);
    gl.uniform1f(U('own'), 1);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.drawElements(gl.TRIANGLES, idx.length, big ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT, 0);
    if (picked !== null) {
      const sym = current();
      const image = sym ? sym.map[picked] : -1;
      gl.disable(gl.DEPTH_TEST); gl.uniform1f(U('own'), 0);
      for (const [v, col] of [[picked, [0.85, 0.1, 0.1]], [image, [0.1, 0.2, 0.9]]]) {
        if (v < 0) continue;
        gl.uniform1f(U('s'), 12); gl.uniform3f(U('col'), col[0], col[1], col[2]);
        gl.drawArrays(gl.POINTS, v, 1);
      }
      if (label) label.textContent = 'vertex ' + picked + ' → ' + (image >= 0 ? 'vertex ' + image : 'outside the region');
    }
    document.body.dataset.viewer = 'drawn';
  };
  let drag = null, moved = false;
  canvas.onmousedown = e => { drag = [e.clientX, e.clientY]; moved = false; };
  window.onmouseup = e => {
    if (drag && !moved) pick(e);
    drag = null;
  };
  window.onmousemove = e => {
    if (!drag) return;
    const dx = e.clientX - drag[0], dy = e.clientY - drag[1];
    if (Math.abs(dx) + Math.abs(dy) > 2) moved = true;
    yaw += dx * 0.01; pitch = Math.max(-1.5, Math.min(1.5, pitch + dy * 0.01)); drag = [e.clientX, e.clientY]; draw();
  };
  canvas.onwheel = e => { e.preventDefault(); zoom *= Math.exp(-e.deltaY * 0.001); draw(); };
  if (select) select.onchange = () => { recolour(); draw(); };
  // The nearest vertex (in front) within 8 pixels of the click.
  function pick(e) {
    const m = matrix(), b = canvas.getBoundingClientRect(), x = e.clientX - b.left, y = e.clientY - b.top;
    let best = null, bestZ = Infinity;
    for (let i = 0; i < n; i++) {
      const p = [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]];
      const sx = (m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + 1) * 0.5 * canvas.width;
      const sy = (1 - (m[1] * p[0] + m[5] * p[1] + m[9] * p[2])) * 0.5 * canvas.height;
      const sz = m[2] * p[0] + m[6] * p[1] + m[10] * p[2];
      if (Math.hypot(sx - x, sy - y) < 8 && sz < bestZ) { best = i; bestZ = sz; }
    }
    if (best !== null) { picked = best; draw(); }
  }
  // A link may name a vertex: `#pick=V` (and `&sym=ID`) marks it and its image on load.
  const hash = new URLSearchParams(location.hash.slice(1));
  if (select && hash.has('sym')) { select.value = hash.get('sym'); recolour(); }
  const v0 = parseInt(hash.get('pick'), 10);
  if (v0 >= 0 && v0 < n) picked = v0;
  draw();
})();

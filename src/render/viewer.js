// The evorec HTML viewer: reads the page's JSON, draws the scan and each object with three.js
// (r111, inlined before this script), orbits with OrbitControls, toggles each object.
(function () {
  'use strict';
  var state = { ready: false, detections: 0, candidates: 0, drawn: 0, calls: 0, error: '' };
  window.evorec = state;
  var data = JSON.parse(document.getElementById('evorec-data').textContent);
  var panel = document.getElementById('toggles');
  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true });
  } catch (e) {
    state.error = 'WebGL is not available: ' + e.message;
    document.getElementById('status').textContent = state.error;
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  document.body.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  scene.background = new THREE.Color(0x181a1f);
  var v = function (a) { return new THREE.Vector3(a[0], a[1], a[2]); };
  var eye = v(data.eye), target = v(data.target);
  var distance = eye.distanceTo(target);
  var camera = new THREE.PerspectiveCamera(data.fov_deg, window.innerWidth / window.innerHeight,
                                           distance / 1000, distance * 100);
  camera.up.copy(v(data.up));
  camera.position.copy(eye);
  scene.add(camera);
  scene.add(new THREE.AmbientLight(0xffffff, 0.35));
  var light = new THREE.DirectionalLight(0xffffff, 0.75);
  camera.add(light);  // a headlight: lit from where one looks
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(target);
  controls.update();

  function pointsObject(positions, colours, colour, size) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(positions), 3));
    var m;
    if (colours) {
      g.setAttribute('color', new THREE.BufferAttribute(new Uint8Array(colours), 3, true));
      m = new THREE.PointsMaterial({ size: size, vertexColors: THREE.VertexColors });
    } else {
      m = new THREE.PointsMaterial({ size: size, color: colour });
    }
    return new THREE.Points(g, m);
  }

  function modelObject(o) {
    var colour = new THREE.Color(o.colour[0] / 255, o.colour[1] / 255, o.colour[2] / 255);
    if (o.faces.length === 0) return pointsObject(o.vertices, null, colour, pointSize * 1.5);
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(o.vertices), 3));
    g.setIndex(o.faces);
    g.computeVertexNormals();
    var m = o.candidate
        ? new THREE.MeshBasicMaterial({ color: colour, wireframe: true, transparent: true, opacity: 0.6 })
        : new THREE.MeshLambertMaterial({ color: colour, side: THREE.DoubleSide, transparent: true,
                                          opacity: 0.85 });
    return new THREE.Mesh(g, m);
  }

  function addToggle(object, text, colour, checked) {
    var row = document.createElement('label');
    var box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = checked;
    object.visible = checked;
    box.addEventListener('change', function () { object.visible = box.checked; });
    var swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = colour;
    row.appendChild(box);
    row.appendChild(swatch);
    row.appendChild(document.createTextNode(text));
    panel.appendChild(row);
  }

  // three.js draws a point of size s at depth z as s * (height / 2) / z pixels, not with the
  // camera's focal length (height / 2) / tan(fov / 2): scaled so it covers its width in metres.
  var pointSize = data.point_size / Math.tan(data.fov_deg * Math.PI / 360);
  var scan = pointsObject(data.points, data.colours, null, pointSize);
  scan.userData.kind = 'scan';
  scene.add(scan);
  addToggle(scan, 'scan (' + data.points.length / 3 + ' points)', '#ccc', true);
  data.objects.forEach(function (o) {
    var object = modelObject(o);
    object.userData.kind = o.candidate ? 'candidate' : 'detection';
    scene.add(object);
    var css = 'rgb(' + o.colour.join(',') + ')';
    var text = (o.candidate ? 'candidate: ' : '') + o.label + ' (' + o.score.toFixed(3) + ')';
    addToggle(object, text, css, !o.candidate);
    if (o.candidate) state.candidates++; else state.detections++;
  });
  state.drawn = scene.children.filter(function (c) { return c.userData.kind; }).length;

  window.addEventListener('resize', function () {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
  });
  function frame() {
    requestAnimationFrame(frame);
    controls.update();
    renderer.render(scene, camera);
    state.calls = renderer.info.render.calls;  // draw calls of the last frame
    state.ready = true;
  }
  frame();
})();

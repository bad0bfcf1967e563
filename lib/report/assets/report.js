// The report's episode viewer (lib/report/report.cpp compiles it in: report.html stays one
// file). Reads the JSON in #report-data; sets body[data-rendered] when done (the browser test).
(function () {
  var errors = [];
  window.addEventListener('error', function (e) {
    errors.push(String(e.message));
    document.getElementById('errors').textContent = 'script errors: ' + errors.join('; ');
  });
  var D = JSON.parse(document.getElementById('report-data').textContent);
  var select = document.getElementById('episode-select');
  var view = document.getElementById('episode-view');
  function el(tag, text, cls) { var e = document.createElement(tag); if (text !== undefined) e.textContent = text; if (cls) e.className = cls; return e; }
  function letter(i) { return String.fromCharCode(65 + i); }
  // Where a bearing falls in the strip of 12 views (view k faces k*30 deg clockwise).
  function stripX(bearing, hfov) {
    var k = ((Math.round(bearing / 30) % 12) + 12) % 12;
    var off = bearing - 30 * k; if (off > 180) off -= 360; if (off < -180) off += 360;
    var frac = 0.5 + 0.5 * Math.tan(off * Math.PI / 180) / Math.tan(hfov * Math.PI / 360);
    return (k + Math.min(1, Math.max(0, frac))) / 12 * 100;
  }
  function show(i) {
    var ep = D.episodes[i];
    view.innerHTML = '';
    if (!ep) { view.appendChild(el('p', 'No episode pictures in this run.')); return; }
    var head = el('div', undefined, 'viewer-head');
    var map = el('img'); map.src = ep.map; map.alt = 'top-down map'; map.id = 'episode-map';
    var info = el('div');
    info.appendChild(el('h3', ep.run + ' / ' + ep.id));
    var ins = el('p', ep.instruction || '(no instruction recorded)'); ins.id = 'episode-instruction'; info.appendChild(ins);
    var m = ep.metrics;
    info.appendChild(el('p', 'NE ' + m.NE.toFixed(2) + ' m, SR ' + (m.success ? 1 : 0) + ', SPL ' + m.SPL.toFixed(2) +
                               ', nDTW ' + m.nDTW.toFixed(2) + ', TL ' + m.TL.toFixed(2) + ' m, ' + ep.steps.length + ' steps'));
    head.appendChild(map); head.appendChild(info); view.appendChild(head);
    ep.steps.forEach(function (s, k) {
      var box = el('div', undefined, 'step');
      var chosen = s.action === 'move' ? ' ' + letter(s.candidate) : '';
      box.appendChild(el('h4', 'Step ' + (k + 1) + ': ' + s.action + chosen));
      if (s.panorama) {
        var pano = el('div', undefined, 'pano'); var img = el('img'); img.src = s.panorama; pano.appendChild(img);
        s.candidates.forEach(function (c, j) {
          var mk = el('span', letter(j), 'marker' + (s.action === 'move' && j === s.candidate ? ' chosen' : ''));
          mk.style.left = stripX(c.bearing_deg, ep.hfov_deg) + '%'; mk.title = c.distance_m.toFixed(2) + ' m';
          pano.appendChild(mk);
        });
        box.appendChild(pano);
      }
      var t = el('table'); var hr = el('tr');
      ['option', 'bearing (deg)', 'distance (m)', 'tags'].forEach(function (h) { hr.appendChild(el('th', h)); });
      t.appendChild(hr);
      s.candidates.forEach(function (c, j) {
        var r = el('tr'); r.appendChild(el('td', letter(j) + (s.action === 'move' && j === s.candidate ? ' (chosen)' : '')));
        r.appendChild(el('td', c.bearing_deg.toFixed(0))); r.appendChild(el('td', c.distance_m.toFixed(2)));
        r.appendChild(el('td', (c.tags || []).join(', '))); t.appendChild(r);
      });
      box.appendChild(t);
      if (s.prompt) {
        var d = el('details'); d.appendChild(el('summary', 'prompt')); d.appendChild(el('pre', s.prompt)); box.appendChild(d);
        box.appendChild(el('p', 'reply:')); box.appendChild(el('pre', s.reply, 'reply'));
      }
      view.appendChild(box);
    });
  }
  D.episodes.forEach(function (ep, i) {
    var o = el('option', ep.run + ' / ' + ep.id); o.value = String(i); select.appendChild(o);
  });
  select.addEventListener('change', function () {
    show(Number(select.value));
    history.replaceState(null, '', '#episode=' + select.value + (/only=viewer/.test(location.hash) ? '&only=viewer' : ''));
  });
  var m = /episode=(\d+)/.exec(location.hash);
  var start = m ? Math.min(Number(m[1]), Math.max(0, D.episodes.length - 1)) : 0;
  select.value = String(start);
  select.dispatchEvent(new Event('change'));
  // #...&only=viewer shows the viewer alone (for screenshots).
  if (/only=viewer/.test(location.hash))
    Array.prototype.forEach.call(document.body.children, function (c) {
      if (c.id !== 'viewer-section' && c.tagName !== 'SCRIPT') c.style.display = 'none';
    });
  document.body.setAttribute('data-rendered', errors.length ? 'with-errors' : 'yes');
})();

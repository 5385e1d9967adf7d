"""An interactive 3D view of rods for a self-contained HTML page: a canvas, the rods'
centrelines and material direction d1 as inline JSON, and ~100 lines of plain JavaScript
(no library, no network): drag to turn, wheel to zoom, a menu to pick the rod.

The tube is drawn as thick segments sorted back to front and shaded by depth, with the
stripe along d1 drawn where d1 faces the viewer, as in `kirchtaylor.plot_rod`.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from .figures import default_radius

__all__ = ["viewer_html"]

_SCRIPT = r"""
(function(){
const D = JSON.parse(document.getElementById('kt-rods').textContent);
const cv = document.getElementById('kt-canvas'), g = cv.getContext('2d');
const sel = document.getElementById('kt-pick');
for (const k of Object.keys(D)) { const o = document.createElement('option');
  o.value = k; o.textContent = D[k].label; sel.appendChild(o); }
let yaw = -Math.PI / 2, pitch = 0, zoom = 1, drag = null;
function draw() {
  const r = D[sel.value], P = r.xyz, Q = r.d1, n = P.length;
  const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
  // screen basis: h (right), u (up), v (towards the viewer); at yaw = -90 deg, pitch = 0
  // h = -e3 (the rod runs left to right), u = e1, v = -e2
  const v = [cp * cy, cp * sy, -sp], u = [-sy, cy, 0];
  const h = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const S = P.map(p => [dot(p, h), dot(p, u), dot(p, v)]);
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const s of S) { x0 = Math.min(x0, s[0]); x1 = Math.max(x1, s[0]);
    y0 = Math.min(y0, s[1]); y1 = Math.max(y1, s[1]); }
  const pad = 3 * r.radius;
  const k = zoom * Math.min((cv.width - 20) / (x1 - x0 + 2 * pad),
                            (cv.height - 20) / (y1 - y0 + 2 * pad));
  const cx = cv.width / 2 - k * (x0 + x1) / 2, cz = cv.height / 2 + k * (y0 + y1) / 2;
  let d0 = Infinity, d1 = -Infinity;  // depth range
  for (const s of S) { d0 = Math.min(d0, s[2]); d1 = Math.max(d1, s[2]); }
  const depth = i => S[i][2] + S[i + 1][2];
  const order = [...Array(n - 1).keys()].sort((a, b) => depth(a) - depth(b));
  g.fillStyle = '#fff'; g.fillRect(0, 0, cv.width, cv.height);
  g.lineCap = 'round';
  // NOTE: tubes and stripes are drawn in depth layers (tubes of a layer, then its
  // stripes): drawn segment by segment, the round cap of the next tube segment would cover
  // half of each stripe piece; drawn in one pass at the end, stripes would show through
  // the strands in front.
  const layers = 16;
  const shade = i => 0.45 + 0.55 * (d1 > d0 ? (depth(i) / 2 - d0) / (d1 - d0) : 1);
  const layer = i => Math.min(layers - 1, Math.floor((shade(i) - 0.45) / 0.55 * layers));
  let start = 0;
  while (start < order.length) {
    let end = start; const L = layer(order[start]);
    while (end < order.length && layer(order[end]) === L) end++;
    for (let j = start; j < end; j++) {
      const i = order[j], a = S[i], b = S[i + 1], f = shade(i);
      g.strokeStyle = `rgb(${Math.round(158 * f)},${Math.round(189 * f)},${Math.round(219 * f)})`;
      g.lineWidth = Math.max(1, 2 * r.radius * k);
      g.beginPath(); g.moveTo(cx + k * a[0], cz - k * a[1]);
      g.lineTo(cx + k * b[0], cz - k * b[1]); g.stroke();
    }
    for (let j = start; j < end; j++) {
      const i = order[j], a = S[i], b = S[i + 1], q = Q[i], f = shade(i);
      if (dot(q, v) <= 0.3) continue;  // the stripe is on the far side of the tube
      const o = 0.75 * r.radius;
      g.strokeStyle = `rgb(${Math.round(204 * f)},${Math.round(64 * f)},${Math.round(26 * f)})`;
      g.lineWidth = Math.max(1, 0.5 * r.radius * k);
      g.beginPath();
      g.moveTo(cx + k * (a[0] + o * dot(q, h)), cz - k * (a[1] + o * dot(q, u)));
      g.lineTo(cx + k * (b[0] + o * dot(Q[i + 1], h)), cz - k * (b[1] + o * dot(Q[i + 1], u)));
      g.stroke();
    }
    start = end;
  }
  g.fillStyle = '#333'; g.font = '13px sans-serif';
  g.fillText(`${r.label}   (drag to turn, wheel to zoom, double-click to reset)`, 10, 18);
}
cv.addEventListener('mousedown', e => { drag = [e.clientX, e.clientY, yaw, pitch]; });
window.addEventListener('mouseup', () => { drag = null; });
window.addEventListener('mousemove', e => { if (!drag) return;
  yaw = drag[2] - (e.clientX - drag[0]) * 0.01;
  pitch = Math.max(-1.5, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01)); draw(); });
cv.addEventListener('wheel', e => { e.preventDefault();
  zoom = Math.max(0.2, Math.min(20, zoom * Math.exp(-e.deltaY * 0.001))); draw(); });
cv.addEventListener('dblclick', () => { yaw = -Math.PI / 2; pitch = 0; zoom = 1; draw(); });
sel.addEventListener('change', draw);
draw();
})();
"""


def viewer_html(rods: dict[str, tuple[str, Any]], *, max_points: int = 700) -> str:
    """An HTML fragment (heading, menu, canvas, data, script) viewing ``rods``.

    Parameters
    ----------
    rods : dict
        ``key -> (label, Orbit)``; orbits without samples are left out.
    max_points : int
        Samples per rod kept (evenly thinned), which bounds the page's size (about 40 kB a
        rod).

    Returns
    -------
    str
        Self-contained: no external script, style or font.
    """
    data = {}
    for key, (label, o) in rods.items():
        if o is None or o.s.size < 2:
            continue
        keep = np.unique(np.linspace(0, o.s.size - 1, min(max_points, o.s.size))
                         .round().astype(int))
        xyz = np.asarray(o.xyz, dtype=float)[keep]
        d1 = np.asarray(o.frame, dtype=float)[keep, 0]
        data[key] = {"label": label, "radius": round(default_radius(o), 4),
                     "xyz": np.round(xyz, 3).tolist(), "d1": np.round(d1, 3).tolist()}
    if not data:
        return ""
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return ("<h2>Rods in 3D (interactive)</h2>\n"
            "<p>Pick a rod; drag to turn it, wheel to zoom. The red stripe is the material"
            " direction d1: its winding about the tube shows the twist.</p>\n"
            f"<p><select id='kt-pick' aria-label='rod'></select></p>\n"
            "<canvas id='kt-canvas' width='1100' height='380'"
            " style='border:1px solid #ccc;max-width:100%'></canvas>\n"
            f"<script type='application/json' id='kt-rods'>{payload}</script>\n"
            f"<script>{_SCRIPT}</script>\n")

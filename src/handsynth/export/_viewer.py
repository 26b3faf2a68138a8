"""A self-contained HTML page that shows a design moving through its task.

The page needs no server and no library: the design's geometry, sampled by
:func:`handsynth.export._geometry.hand_drawing`, is embedded as JSON and drawn on a
canvas. Drag to turn the hand around, scroll to zoom, and move the slider (or press play)
to follow the hand from task pose to task pose. Joint axes are drawn red (revolute) or
blue (prismatic), links dark grey, each fingertip's frame as x/y/z in red/green/blue,
and the task's fingertip frames at every pose as faint frames coloured by pose.
"""

from __future__ import annotations

import json
from html import escape

import numpy as np

from handsynth.export._geometry import HandDrawing

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>__TITLE__</title>
<style>
 body { margin: 0; font: 14px sans-serif; background: #f4f4f0; color: #222; }
 header { padding: 8px 12px; }
 canvas { display: block; background: #fff; border-top: 1px solid #ccc;
          border-bottom: 1px solid #ccc; cursor: grab; }
 .controls { padding: 8px 12px; display: flex; gap: 12px; align-items: center; }
 input[type=range] { flex: 1; }
 .legend span { margin-right: 14px; }
</style>
</head>
<body>
<header><b>__TITLE__</b> &mdash; __SUBTITLE__</header>
<canvas id="view"></canvas>
<div class="controls">
 <button id="play">play</button>
 <input id="frame" type="range" min="0" value="0" step="1">
 <span id="label"></span>
</div>
<div class="controls legend">
 <span style="color:#c0392b">&#9632; revolute axis</span>
 <span style="color:#2c6fbb">&#9632; prismatic axis</span>
 <span style="color:#555">&#9632; link</span>
 <span>&#9632; base (fixed frame origin)</span>
 <span>fingertip frame x/y/z: red/green/blue; task frames coloured by pose</span>
 <span>drag: turn &middot; wheel: zoom</span>
</div>
<script id="data" type="application/json">__DATA__</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const canvas = document.getElementById("view");
const ctx = canvas.getContext("2d");
const slider = document.getElementById("frame");
const label = document.getElementById("label");
slider.max = D.links.length - 1;
let yaw = 0.6, pitch = -0.4, zoom = 1.0, frame = 0, playing = false;
const all = [].concat(D.links.flat(2), D.targets.flat(2), D.fingertips.flat(2));
const centre = [0, 1, 2].map(k => (Math.min(...all.map(p => p[k])) +
                                   Math.max(...all.map(p => p[k]))) / 2);
const poseColours = ["#e67e22", "#16a085", "#8e44ad", "#d35400", "#2980b9",
                     "#27ae60", "#c0392b", "#7f8c8d", "#f39c12", "#1abc9c"];
function resize() {
  canvas.width = window.innerWidth;
  canvas.height = Math.max(320, window.innerHeight - 130);
  draw();
}
function project(p) {
  const x = p[0] - centre[0], y = p[1] - centre[1], z = p[2] - centre[2];
  const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
  const x1 = cy * x - sy * y, y1 = sy * x + cy * y;
  const u = x1, v = cp * z - sp * y1;
  const s = zoom * 0.8 * Math.min(canvas.width, canvas.height) / D.scale;
  return [canvas.width / 2 + s * u, canvas.height / 2 - s * v];
}
function segment(a, b, colour, width, alpha) {
  const p = project(a), q = project(b);
  ctx.globalAlpha = alpha; ctx.strokeStyle = colour; ctx.lineWidth = width;
  ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
}
function triad(f, alpha, colours, width) {
  for (let k = 1; k <= 3; k++) segment(f[0], f[k], colours[k - 1], width, alpha);
}
function draw() {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  D.targets.forEach((pose, k) => pose.forEach(f => {
    const c = poseColours[k % poseColours.length];
    triad(f, 0.45, [c, c, c], 1.5);
  }));
  const L = D.links[frame], A = D.axes[frame], T = D.fingertips[frame];
  L.forEach(s => segment(s[0], s[1], "#555", 3, 1));
  A.forEach((s, j) => segment(s[0], s[1], D.types[j] === "R" ? "#c0392b" : "#2c6fbb", 5, 1));
  T.forEach(f => triad(f, 1, ["#e74c3c", "#27ae60", "#2980b9"], 2));
  ctx.globalAlpha = 1; ctx.fillStyle = "#222";
  const base = project([0, 0, 0]);
  ctx.fillRect(base[0] - 5, base[1] - 5, 10, 10); ctx.fillText("base", base[0] + 8, base[1] + 4);
  T.forEach((f, i) => { const p = project(f[0]); ctx.fillText(D.names[i], p[0] + 6, p[1] - 6); });
  label.textContent = "pose " + (D.pose[frame] + 1).toFixed(2) + " of " + D.targets.length;
  slider.value = frame;
}
let drag = null;
canvas.addEventListener("mousedown", e => { drag = [e.clientX, e.clientY]; });
window.addEventListener("mouseup", () => { drag = null; });
window.addEventListener("mousemove", e => {
  if (!drag) return;
  yaw += (e.clientX - drag[0]) * 0.01; pitch += (e.clientY - drag[1]) * 0.01;
  drag = [e.clientX, e.clientY]; draw();
});
canvas.addEventListener("wheel", e => {
  e.preventDefault(); zoom *= Math.exp(-e.deltaY * 0.001); draw();
}, { passive: false });
slider.addEventListener("input", () => { frame = +slider.value; draw(); });
document.getElementById("play").addEventListener("click", e => {
  playing = !playing; e.target.textContent = playing ? "pause" : "play";
});
setInterval(() => { if (playing) { frame = (frame + 1) % D.links.length; draw(); } }, 60);
window.addEventListener("resize", resize);
resize();
</script>
</body>
</html>
"""


def _rounded(a: np.ndarray) -> list:
    return np.round(np.asarray(a, dtype=float), 6).tolist()


def viewer_html(
    drawing: HandDrawing,
    fingertip_names: tuple[str, ...] | list[str],
    *,
    title: str = "handsynth design",
    subtitle: str = "",
) -> str:
    """The HTML page (a string) that shows ``drawing``; write it to a ``.html`` file."""
    data = {
        "links": _rounded(drawing.links),
        "axes": _rounded(drawing.axes),
        "fingertips": _rounded(drawing.fingertips),
        "targets": _rounded(drawing.targets),
        "types": list(drawing.joint_types),
        "names": list(fingertip_names),
        "pose": _rounded(drawing.pose_of_frame),
        "scale": drawing.scale,
    }
    text = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return (
        _PAGE.replace("__TITLE__", escape(title))
        .replace("__SUBTITLE__", escape(subtitle))
        .replace("__DATA__", text)
    )

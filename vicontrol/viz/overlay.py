"""The text overlay of the browser page: time, normal force, F_d, run status and a colour key.

meshcat 0.3.2 has no command for HTML. Its page runs the JavaScript of a ``set_control``
command (``Viewer.set_control`` evaluates ``callback``), and its server relays and stores
every command it receives under a known command name whatever the payload says
(``ZMQWebSocketBridge.handle_zmq`` forwards the raw payload). So the overlay script is sent as
a ``set_property`` on the node ``/meshcat/overlay_script`` whose payload is a ``set_control``:
the server keeps it like any property, sends it to every page that connects and writes it into
:meth:`~vicontrol.viz.replay.Viewer.static_html`; the page runs it once and gets an
"overlay" button (show/hide) in its controls.

The script draws a ``<div id="vicontrol-overlay">`` (the readout ``#vicontrol-readout`` and
the key ``#vicontrol-key``) and refreshes it every animation frame from the property
``vicontrol`` of the node ``/meshcat/overlay`` (set with :func:`overlay_data`): a recorded
run's series (``mode: "replay"``, read at the animation's time) or the live view's last
sample (``mode: "live"``). It also makes meshcat's time slider work before "play" is pressed:
meshcat only activates the animation's actions in ``Animator.play()``, so seeking a freshly
loaded animation moved nothing; the script activates them (without playing) whenever a new
animation is loaded. And it repairs the material lists meshcat's Collada loading leaves with
entries that are not materials (multi-material ``.dae`` meshes, such as the UR5's: those parts
were not drawn), giving each such entry a grey copy of a valid material of the same mesh.
"""

from __future__ import annotations

import json

import numpy as np

#: Scene paths (under meshcat's root ``/meshcat``).
OVERLAY_NODE = "overlay"
OVERLAY_SCRIPT_NODE = "overlay_script"
#: Name of the button that shows or hides the overlay in meshcat's controls.
OVERLAY_BUTTON = "overlay"

_SCRIPT = r"""(() => {
  const KEY = __KEY__;
  let box = document.getElementById("vicontrol-overlay");
  if (!box) {
    box = document.createElement("div");
    box.id = "vicontrol-overlay";
    box.style.cssText = "position:absolute;left:8px;top:8px;z-index:10;padding:6px 9px;" +
      "background:rgba(255,255,255,0.82);border-radius:4px;color:#111;pointer-events:none;" +
      "font:13px/1.35 monospace;white-space:pre";
    const readout = document.createElement("div");
    readout.id = "vicontrol-readout";
    const key = document.createElement("div");
    key.id = "vicontrol-key";
    key.style.marginTop = "4px";
    for (const [color, label] of KEY) {
      const row = document.createElement("div");
      const sw = document.createElement("span");
      sw.style.cssText = "display:inline-block;width:12px;height:12px;margin-right:6px;" +
        "vertical-align:middle;background:" + color;
      row.appendChild(sw);
      row.appendChild(document.createTextNode(label));
      key.appendChild(row);
    }
    box.appendChild(readout);
    box.appendChild(key);
    document.body.appendChild(box);
  }
  const readout = document.getElementById("vicontrol-readout");
  const num = (x, d) => (x === null || x === undefined || !isFinite(x)) ? "-" : x.toFixed(d);
  const data = () => {
    const root = viewer.scene_tree.children["meshcat"];
    const node = root && root.children["__NODE__"];
    return node ? node.object.vicontrol : null;
  };
  const sample = (d, t) => {
    if (d.mode !== "replay") return {t: d.t, f: d.f, fd: d.fd, contact: d.contact};
    let lo = 0, hi = d.t.length - 1;
    const tt = d.t[0] + t * d.speed;
    while (lo < hi) {
      const m = (lo + hi + 1) >> 1;
      if (d.t[m] <= tt + 1e-9) lo = m; else hi = m - 1;
    }
    return {t: d.t[lo], f: d.f[lo], fd: d.fd[lo], contact: d.contact[lo]};
  };
  // meshcat's Collada loading leaves some entries of a multi-material mesh's material list
  // not a material (the UR5's shoulder, upper arm and wrists were drawn without those parts):
  // each such entry takes a grey copy of a valid material of the same mesh; done to each
  // object as meshcat puts it in the scene (set_object, also after an asynchronous load) and
  // once to what is there already, not on every frame
  const repairMaterials = root => {
    root.traverse(o => {
      if (!o.isMesh || !Array.isArray(o.material)) return;
      const valid = o.material.find(m => m && m.isMaterial);
      if (!valid || o.material.every(m => m && m.isMaterial)) return;
      o.material = o.material.map(m => {
        if (m && m.isMaterial) return m;
        const grey = valid.clone();
        if (grey.color) grey.color.setHex(0xa0a0a0);
        return grey;
      });
      viewer.set_dirty();
    });
  };
  if (!viewer.__vicontrolRepairs) {
    viewer.__vicontrolRepairs = true;
    const setObject = viewer.set_object.bind(viewer);
    viewer.set_object = (path, object) => { repairMaterials(object); setObject(path, object); };
    repairMaterials(viewer.scene);
  }
  let actions = null;
  const tick = () => {
    const an = viewer.animator;
    if (an && an.actions !== actions && an.actions.length > 0) {
      actions = an.actions;  // a new animation: activate it so that the slider moves it
      for (const a of actions) a.play();
      an.mixer.update(0);
      viewer.set_dirty();
    }
    const d = data();
    if (d && d.t !== undefined) {
      const s = sample(d, an ? an.time : 0);
      readout.textContent = "t = " + num(s.t, 3) + " s" + (s.contact ? "   in contact" : "") +
        "\nf = " + num(s.f, 2) + " N   F_d = " + num(s.fd, 2) + " N\nrun: " + d.status;
    }
    requestAnimationFrame(tick);
  };
  if (!window.__vicontrolOverlay) { window.__vicontrolOverlay = true; tick(); }
  return () => { box.style.display = box.style.display === "none" ? "" : "none"; };
})()"""


def overlay_command(key: list[tuple[int, str]], path: str) -> dict:
    """The ``set_control`` payload that installs the overlay in a meshcat page.

    Args:
        key: The colour key: ``(0xRRGGBB, label)`` pairs.
        path: The meshcat path the command is stored under (``/meshcat/overlay_script``).
    """
    rows = [[f"#{int(c):06x}", str(label)] for c, label in key]
    script = _SCRIPT.replace("__KEY__", json.dumps(rows)).replace("__NODE__", OVERLAY_NODE)
    return {"type": "set_control", "path": path, "name": OVERLAY_BUTTON, "callback": script}


def _finite_list(x, digits: int) -> list:
    """Floats rounded to ``digits`` (NaN and inf as None: msgpack and JSON both carry it)."""
    return [None if not np.isfinite(v) else round(float(v), digits)
            for v in np.asarray(x, float).ravel()]


def overlay_data(t, f, fd, contact, status: str, speed: float | None = None) -> dict:
    """The value of the overlay node's property ``vicontrol``.

    Args:
        t: Time [s]: one sample (live) or the replayed samples, shape (N,).
        f: Normal contact force [N], same shape.
        fd: Desired normal force F_d [N], same shape (NaN: none).
        contact: In contact, same shape.
        status: The run's status (``"running"``, ``"completed"``, ...).
        speed: Replay: simulated seconds per second of playback; ``None`` for a live sample.

    Returns:
        The mapping sent with ``set_property("vicontrol", ...)``.
    """
    if speed is None:
        return {"mode": "live", "t": float(t), "f": _finite_list(f, 3)[0],
                "fd": _finite_list(fd, 3)[0], "contact": bool(contact), "status": str(status)}
    return {"mode": "replay", "speed": float(speed), "t": _finite_list(t, 4),
            "f": _finite_list(f, 3), "fd": _finite_list(fd, 3),
            "contact": [bool(c) for c in np.asarray(contact, bool).ravel()],
            "status": str(status)}

"""One self-contained, offline HTML page that replays recorded meshcat commands.

The page inlines meshcat's bundled viewer (``meshcat/viewer/dist/main.min.js`` from the installed
package) and the commands, base64-encoded: gzip-compressed as one blob by default (decoded with the
browser's ``DecompressionStream``), or one base64 string per command. No URL is fetched: the page
works from a file, with no server and no network.

The page's contract (used by its browser tests):

- ``window.viewer`` is the ``MeshCat.Viewer``;
- each command is replayed through ``viewer.handle_command_bytearray`` inside ``try``/``catch``;
  failures (and uncaught page errors) go to ``window.__pmp_errors`` and are listed on the page;
- ``window.__pmp_info`` is the scene's description (node paths, camera, legend);
- ``window.__pmp_loaded`` becomes true once every command was replayed;
- ``window.__pmp_timing`` holds ``decode_ms`` and ``replay_ms``.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import os
import struct
from pathlib import Path

from ..run_folder import PAGE_GENERATOR, open_unique_file
from ..signals import signals_held
from .errors import ViewerError
from .recorder import import_meshcat
from .scene import Scene

VIEWER_JS = Path("viewer") / "dist" / "main.min.js"
"""meshcat's bundled viewer, relative to the meshcat package."""

STYLE = """
body { margin: 0; font: 13px/1.35 system-ui, sans-serif; }
#meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }
#pmp-panel { position: absolute; top: 8px; left: 8px; max-width: 330px; padding: 8px 10px;
  background: rgba(255, 255, 255, 0.85); border-radius: 6px; color: #222; }
#pmp-panel h1 { font-size: 15px; margin: 0 0 4px; }
#pmp-panel ul { list-style: none; margin: 4px 0; padding: 0; }
#pmp-panel li span { display: inline-block; width: 11px; height: 11px; margin-right: 6px;
  border-radius: 50%; vertical-align: -1px; }
#pmp-panel .hint { color: #555; font-size: 12px; }
#pmp-errors { position: absolute; bottom: 8px; left: 8px; right: 8px; max-height: 35vh;
  overflow: auto; padding: 8px 10px; background: #fde2e1; color: #8a1010;
  border: 1px solid #d62728; border-radius: 6px; white-space: pre-wrap; }
#pmp-errors[hidden] { display: none; }
"""

REPLAY_JS = r"""
(function () {
  "use strict";
  var info = JSON.parse(document.getElementById("pmp-info").textContent);
  window.__pmp_info = info;
  window.__pmp_errors = [];
  window.__pmp_loaded = false;
  var box = document.getElementById("pmp-errors");
  function report(where, err) {
    var message = (err && err.message) ? err.message : String(err);
    window.__pmp_errors.push({where: where, message: message});
    box.hidden = false;
    box.textContent = window.__pmp_errors.length + " error(s) while building the scene:\n" +
      window.__pmp_errors.map(function (e) { return e.where + ": " + e.message; }).join("\n");
  }
  window.addEventListener("error", function (e) { report("page", e.error || e.message); });
  window.addEventListener("unhandledrejection", function (e) { report("page", e.reason); });

  function bytes(b64) {
    var bin = atob(b64), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  function commands() {
    var text = document.getElementById("pmp-commands").textContent.trim();
    if (info.encoding !== "gzip") {
      return Promise.resolve(text ? text.split(/\s+/).map(bytes) : []);
    }
    if (typeof DecompressionStream === "undefined") {
      return Promise.reject(new Error("this browser has no DecompressionStream: " +
        "re-export the page uncompressed (compress=False)"));
    }
    var stream = new Blob([bytes(text)]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Response(stream).arrayBuffer().then(function (buffer) {
      var all = new Uint8Array(buffer), view = new DataView(buffer), list = [], at = 0;
      while (at < all.length) {
        var n = view.getUint32(at, true);
        list.push(all.slice(at + 4, at + 4 + n));
        at += 4 + n;
      }
      return list;
    });
  }
  function placeCamera(camera) {
    // meshcat's scene is Z-up inside a Y-up three.js world: (x, y, z) -> (x, z, -y).
    var t = camera.target, p = camera.position;
    viewer.controls.target.set(t[0], t[2], -t[1]);
    viewer.camera.position.set(p[0], p[2], -p[1]);
    viewer.controls.update();
    viewer.set_dirty();
  }

  var viewer;
  try {
    viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
    window.viewer = viewer;
  } catch (e) {
    report("viewer", e);
    window.__pmp_loaded = true;
    return;
  }
  var t0 = performance.now(), t1 = t0;
  window.__pmp_timing = {};
  commands().then(function (list) {
    t1 = performance.now();
    window.__pmp_timing.decode_ms = t1 - t0;
    if (list.length !== info.commands.length) {
      report("decode", new Error("expected " + info.commands.length + " commands, got " + list.length));
    }
    list.forEach(function (cmd, i) {
      try {
        viewer.handle_command_bytearray(cmd);
      } catch (e) {
        report("command " + i + " (" + (info.commands[i] || "?") + ")", e);
      }
    });
    try { placeCamera(info.camera); } catch (e) { report("camera", e); }
    window.__pmp_timing.replay_ms = performance.now() - t1;
    window.__pmp_timing.start_ms = t0;
  }).catch(function (e) {
    report("decode", e);
  }).then(function () {
    window.__pmp_loaded = true;
    document.body.setAttribute("data-pmp-loaded", "true");
  });
})();
"""


def viewer_js() -> str:
    """The bundled meshcat viewer JavaScript, read from the installed package.

    Raises:
        ViewerError: when the installed meshcat has no bundled viewer.
    """
    meshcat = import_meshcat()
    path = Path(meshcat.__file__).parent / VIEWER_JS
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ViewerError(f"cannot read meshcat's viewer: {exc.strerror}", file=str(path)) from exc
    if "</script" in text.lower():
        raise ViewerError(
            "meshcat's viewer contains '</script' and cannot be inlined", file=str(path)
        )
    return text


def encode_commands(commands: list[bytes], compress: bool) -> str:
    """The commands as the page's text: one gzip blob of length-prefixed commands, or one line each."""
    if compress:
        blob = b"".join(struct.pack("<I", len(c)) + c for c in commands)
        return base64.b64encode(gzip.compress(blob, compresslevel=6, mtime=0)).decode("ascii")
    return "\n".join(base64.b64encode(c).decode("ascii") for c in commands)


def _json_for_script(value) -> str:
    return json.dumps(value, separators=(",", ":")).replace("</", "<\\/")


def render_page(scene: Scene, *, compress: bool = True) -> str:
    """The HTML text of a scene.

    Args:
        scene: The recorded scene.
        compress: gzip the commands (about half the size; needs ``DecompressionStream``, in every
            current browser).
    """
    info = dict(scene.info)
    info["encoding"] = "gzip" if compress else "base64"
    info["commands"] = [f"{kind} {path}".strip() for kind, path in scene.entries]
    title = html.escape(f"{info.get('title', 'scene')} — pmp_pin")
    legend = "".join(
        f'<li><span style="background:{html.escape(e["color"])}"></span>{html.escape(e["label"])}</li>'
        for e in info.get("legend", [])
    )
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in info.get("notes", []))
    switches = ", ".join(
        f"Scene &rsaquo; {html.escape(g['root'].rsplit('/', 1)[-1])}"
        for g in info.get("ghosts", [])
    )
    panel = (
        f"<h1>{html.escape(str(info.get('title', '')))}</h1>"
        f"<div>{html.escape(str(info.get('robot', '')))}, "
        f"{info.get('duration_s', 0.0):.2f} s at {info.get('fps', 0):g} frames/s</div>"
        f"<ul>{legend}</ul>"
        + (f'<ul class="hint">{notes}</ul>' if notes else "")
        + '<div class="hint">Play / pause: Animations &rsaquo; default (controls, top right). '
        + (f"Show or hide a ghost: {switches}. " if switches else "")
        + "Drag to orbit, scroll to zoom.</div>"
    )
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"{generator_meta()}\n"
        f"<title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        '<div id="meshcat-pane"></div>\n'
        f'<div id="pmp-panel">{panel}</div>\n'
        '<div id="pmp-errors" hidden></div>\n'
        f"<script>\n{viewer_js()}\n</script>\n"
        f'<script type="application/json" id="pmp-info">{_json_for_script(info)}</script>\n'
        f'<script type="text/plain" id="pmp-commands">\n{encode_commands(scene.commands, compress)}\n</script>\n'
        f"<script>{REPLAY_JS}</script>\n"
        "</body>\n</html>\n"
    )


def generator_meta() -> str:
    """The ``<meta name="generator">`` tag that tells a page pmp-pin wrote (``is_pmp_pin_page``)."""
    from .. import __version__

    return f'{PAGE_GENERATOR} {html.escape(__version__)}">'


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary sibling file (no half-written page).

    The file gets the umask's mode, like every file of a run folder.

    Raises:
        ViewerError: naming the file when it cannot be written.
    """
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            with signals_held():  # a signal is delivered inside the try: the file goes
                fd, tmp = open_unique_file(path.parent, f".{path.name[:64]}.", ".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, path)
        except BaseException:
            if tmp is not None:
                tmp.unlink(missing_ok=True)  # our own temporary file
            raise
    except OSError as exc:
        raise ViewerError(f"cannot write the page: {exc.strerror or exc}", file=str(path)) from exc

"""The operator console: the paper's Fig. 6 GUI as a web page, served while a mission runs.

``sim --console`` and ``run --console`` open it (``server.Console``). It is one
more listener of the executive's event stream (``hub``), its controls enter the
mission through the robot's operator input like the terminal's commands
(``controls``), and the page is plain HTML, JavaScript and SVG from ``static/``.
Needs the ``console`` extra (Starlette, uvicorn). docs/console.md has the JSON
interface.
"""

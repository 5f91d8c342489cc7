"""MissionLab's own files, made ours: ``missionctl import``.

``command`` reads mlab command files as scenarios, ``cdl`` reads cfgedit's
missions as missions of ours, ``convert`` tells the kinds apart and writes our
files. Overlays (``.ovl``) are maps, so their reader is the deliberative
subsystem's (``deliberative/overlay.py``: every ``--map`` takes one). Each
format's grammar is ``grammar/*.lark``, parsed through ``missionctl.syntax``,
which gives all of them one error path.
"""

"""MissionLab's own files, read as ours: one module per format.

``overlay`` reads overlays (``.ovl``) as floor maps, ``command`` reads mlab
command files as scenarios, ``convert`` tells the kinds apart and writes our
files (``missionctl import``). Each format's grammar is ``grammar/*.lark``,
parsed through ``syntax``, which gives all of them one error path.
"""

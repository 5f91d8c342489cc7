"""``python -m missionctl``: the same as the ``missionctl`` command."""

from missionctl.cli import main

main()

"""missionctl: motivated, behavior-based robot missions (Stoytchev & Arkin, 2004)."""

__version__ = "0.1.0"

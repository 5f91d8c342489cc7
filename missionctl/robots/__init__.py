"""Robots: the interface the executive drives, and its two implementations."""

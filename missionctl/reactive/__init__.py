"""Reactive control: primitive motor schemas combined into assemblages."""

"""The executive: the tick loop that runs a compiled mission on a robot."""

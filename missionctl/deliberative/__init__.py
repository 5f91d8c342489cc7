"""The deliberative subsystem (the paper's section 3.1): floor plans, the planner, place queries.

Heavy modules (shapely, numpy) load only when a submodule is imported.
"""

"""Grasp planner, by pipeline stage: ``problem`` (building), ``sampling``, ``closing``
(approach and closing), ``contacts``, ``quality`` (wrenches and metrics), ``criteria``,
``results``; ``physics`` validation and ``batch`` planning beside them; ``collision`` is
the only user of python-fcl.  Import from the modules themselves: this package imports
nothing, so that a command that needs one module (``gddl check`` reads the settings) does
not load SciPy.
"""

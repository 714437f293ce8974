"""jsbcub's package data, in an installed wheel only.

The wheel ships the repository's ``aircraft/``, ``controllers/`` and ``scripts/scenarios/``
here as ``aircraft/``, ``controllers/`` and ``scenarios/`` (``setup.py`` maps them without
moving them). In a source checkout this folder holds only this file and the data is read
in the work tree; :mod:`jsbcub.resources` decides which.
"""

"""Stage 3, what lands where: the target field, the deposit, drift, and the paper's indicators.

:mod:`.target` (``Field``: the area to spray, local metres), :mod:`.deposit` (coverage
grids, deposition, straight passes in closed form), :mod:`.indicators` (CR/OR/U of Eq. 7-9, the
deposit's CV and CU), :mod:`.drift`
(droplet spectra, settling, drift, ``Weather``), :mod:`.evaluate` (``evaluate_irrigation``:
the report of a path).

May import: errors, terrain, flight.
"""

"""Stage 2, what the aircraft can fly and how close to the ground: limits, margins, hazards, checks.

:mod:`.aircraft` (``FixedWing``), :mod:`.presets` (aircraft measured in JSBSim and their
planning limits), :mod:`.geometry` (segments, distance along a track), :mod:`.vertical`
(the one flyable vertical profile, ``flyable_profile``, over the one safe floor),
:mod:`.margin` (clearance + DEM accuracy + canopy, coarse cells), :mod:`.hazards` (no-fly
zones, wires, masts), :mod:`.safety` (``Safety``: the margin's parts, the hazards, the
end-point checks), :mod:`.feasibility` (``check_path``: every hard limit, judged once),
:mod:`.jit` (numba, loaded lazily for the compiled kernels of this stage and the route search).

May import: errors, terrain.
"""

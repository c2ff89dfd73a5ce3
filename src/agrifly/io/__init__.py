"""Every file in or out, and every rendering of a result: nothing below this package reads or writes.

:mod:`.atomic` (atomic writes), :mod:`.jsonio`, :mod:`.pathcsv` (``path.csv`` written and
read, ``flown.csv``), :mod:`.geofiles` (fields and obstacles from GeoJSON and KML),
:mod:`.missionfiles` (QGroundControl ``.plan``, ``QGC WPL 110``, GeoJSON, KML),
:mod:`.figures` (PNG figures and the figure worker), :mod:`.viewer` (``mission.html``),
:mod:`.report` (the printed reports), :mod:`.progress` (the progress line of long searches on
a terminal), :mod:`.rundir` (a run directory written whole, read back, redrawn).

May import: errors, terrain, flight, spray, optimizers, spec, planning, mission.
"""

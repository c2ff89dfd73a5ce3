<?xml version="1.0"?>
<!--
  Brushless DC motor of the agrifly Aerosonde-class model: the motor and battery of Beard &
  McLain, "Small Unmanned Aircraft" (2nd ed., propulsion addendum): K_V = 145 rpm/V,
  R = 0.042 ohm, no-load current i0 = 1.5 A, a 12-cell battery of 44.4 V.  JSBSim's
  brushless_dc_motor model is used rather than its constant-power electric engine, whose
  torque at rest is unbounded (JSBSim issues #333 and #1269).
-->
<brushless_dc_motor name="aerosonde_motor">
  <velocityconstant> 145 </velocityconstant>
  <coilresistance> 0.042 </coilresistance>
  <noloadcurrent> 1.5 </noloadcurrent>
  <maxvolts> 44.4 </maxvolts>
</brushless_dc_motor>

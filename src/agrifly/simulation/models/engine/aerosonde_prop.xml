<?xml version="1.0"?>
<!--
  20 x 0.508 m fixed-pitch propeller of the agrifly Aerosonde-class model.

  C_THRUST(J) = C_T2 J^2 + C_T1 J + C_T0 and C_POWER(J) = 2 pi (C_Q2 J^2 + C_Q1 J + C_Q0), the
  quadratic fits of Beard & McLain, "Small Unmanned Aircraft" (2nd ed., propulsion addendum):
  C_T2 = -0.1079, C_T1 = -0.06044, C_T0 = 0.09357; C_Q2 = -0.01664, C_Q1 = 0.004970,
  C_Q0 = 0.005230; J = V / (n D).  Moment of inertia: a 60 g blade pair, m D^2 / 12.
-->
<propeller name="aerosonde_prop">
  <ixx unit="KG*M2"> 0.0013 </ixx>
  <diameter unit="IN"> 20 </diameter>
  <numblades> 2 </numblades>
  <constspeed> 0 </constspeed>
  <table name="C_THRUST" type="internal">
    <tableData>
      0.00   0.09357
      0.10   0.08645
      0.20   0.07717
      0.30   0.06573
      0.40   0.05213
      0.50   0.03638
      0.60   0.01846
      0.70  -0.00161
      0.80  -0.02384
      0.90  -0.04823
      1.00  -0.07477
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <tableData>
      0.00   0.03286
      0.10   0.03494
      0.20   0.03492
      0.30   0.03282
      0.40   0.02862
      0.50   0.02234
      0.60   0.01396
      0.70   0.00349
      0.80  -0.00907
      0.90  -0.02372
      1.00  -0.04046
    </tableData>
  </table>
</propeller>

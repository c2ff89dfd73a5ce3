<?xml version="1.0"?>
<!--
  Aerosonde-class agricultural fixed-wing UAV for agrifly's flight simulation.

  Written by the agrifly developers from the published model of R. W. Beard and T. W. McLain,
  "Small Unmanned Aircraft: Theory and Practice" (Princeton University Press), Appendix E,
  second-edition coefficients (as corrected in the book's supplement): geometry, inertia,
  the stall-blended lift of Eqs. 4.9-4.10 (M = 50, alpha0 = 0.47 rad) and the linear
  stability derivatives below.  Choices of ours, stated so they can be checked:
  * mass 13.5 kg: the 11 kg airframe plus 2.5 kg of spray liquid at the centre of gravity;
    inertias are the airframe's;
  * drag in the quadratic form of Eq. 4.11 with the table's C_D0 = 0.043 as parasitic drag
    and e = 0.9, plus C_Ddelta_e |delta_e|;
  * C_np = -0.069 (transcriptions of the table differ in its sign; negative is the usual
    adverse-yaw sign);
  * surfaces: aileron and rudder +/-25 deg, elevator +/-30 deg.  Commands follow JSBSim's
    pilot convention (positive aileron rolls right, positive elevator pitches down, positive
    rudder yaws right), each summed with its trim command as JSBSim's trimmer expects; the
    book's rudder sign is the opposite, hence fcs/rudder-book-rad.
  Axes: forces in lbf = qbar (psf) S (ft^2) C, moments times b or c (ft); the reference point
  is the centre of gravity.
-->
<fdm_config name="aerosonde" version="2.0" release="BETA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">
 <fileheader>
  <author>agrifly developers</author>
  <description>Aerosonde-class UAV after Beard and McLain, Small Unmanned Aircraft, Appendix E</description>
 </fileheader>
 <metrics>
   <wingarea unit="M2"> 0.55 </wingarea>
   <wingspan unit="M"> 2.8956 </wingspan>
   <chord unit="M"> 0.18994 </chord>
   <htailarea unit="M2"> 0 </htailarea>
   <htailarm unit="M"> 0 </htailarm>
   <vtailarea unit="M2"> 0 </vtailarea>
   <vtailarm unit="M"> 0 </vtailarm>
   <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
   <location name="EYEPOINT" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
   <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
 </metrics>
 <mass_balance>
   <ixx unit="KG*M2"> 0.8244 </ixx>
   <iyy unit="KG*M2"> 1.135 </iyy>
   <izz unit="KG*M2"> 1.759 </izz>
   <ixz unit="KG*M2"> 0.1204 </ixz>
   <emptywt unit="KG"> 11.0 </emptywt>
   <location name="CG" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
   <pointmass name="spray liquid">
     <weight unit="KG"> 2.5 </weight>
     <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
   </pointmass>
 </mass_balance>
 <ground_reactions>
  <contact type="STRUCTURE" name="NOSE">
    <location unit="M"> <x> -0.6 </x> <y> 0 </y> <z> -0.15 </z> </location>
    <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
    <spring_coeff unit="N/M"> 2000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 200 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="LEFT_WING">
    <location unit="M"> <x> 0.1 </x> <y> -1.4 </y> <z> -0.1 </z> </location>
    <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
    <spring_coeff unit="N/M"> 2000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 200 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="RIGHT_WING">
    <location unit="M"> <x> 0.1 </x> <y> 1.4 </y> <z> -0.1 </z> </location>
    <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
    <spring_coeff unit="N/M"> 2000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 200 </damping_coeff>
  </contact>
 </ground_reactions>
 <propulsion>
   <engine file="aerosonde_motor">
     <thruster file="aerosonde_prop">
       <location unit="M"> <x> -0.5 </x> <y> 0 </y> <z> 0 </z> </location>
       <orient unit="DEG"> <pitch> 0 </pitch> <roll> 0 </roll> <yaw> 0 </yaw> </orient>
       <sense> 1 </sense>
     </thruster>
   </engine>
 </propulsion>
 <flight_control name="surfaces">
  <channel name="surfaces">
   <summer name="aileron-sum">
     <input>fcs/aileron-cmd-norm</input>
     <input>fcs/roll-trim-cmd-norm</input>
     <clipto><min>-1</min><max>1</max></clipto>
   </summer>
   <pure_gain name="aileron">
     <input>fcs/aileron-sum</input>
     <gain>0.4363</gain>
     <output>fcs/aileron-pos-rad</output>
   </pure_gain>
   <summer name="elevator-sum">
     <input>fcs/elevator-cmd-norm</input>
     <input>fcs/pitch-trim-cmd-norm</input>
     <clipto><min>-1</min><max>1</max></clipto>
   </summer>
   <pure_gain name="elevator">
     <input>fcs/elevator-sum</input>
     <gain>0.5236</gain>
     <output>fcs/elevator-pos-rad</output>
   </pure_gain>
   <summer name="rudder-sum">
     <input>fcs/rudder-cmd-norm</input>
     <input>fcs/yaw-trim-cmd-norm</input>
     <clipto><min>-1</min><max>1</max></clipto>
   </summer>
   <pure_gain name="rudder">
     <input>fcs/rudder-sum</input>
     <gain>0.4363</gain>
     <output>fcs/rudder-pos-rad</output>
   </pure_gain>
   <pure_gain name="rudder-book">
     <input>fcs/rudder-pos-rad</input>
     <gain>-1</gain>
     <output>fcs/rudder-book-rad</output>
   </pure_gain>
  </channel>
 </flight_control>
 <aerodynamics>
  <function name="aero/function/e-minus">
    <description>exp(-M (alpha - alpha0)), Eq. 4.10</description>
    <exp><product><value>50.0</value><difference><value>0.47</value><property>aero/alpha-rad</property></difference></product></exp>
  </function>
  <function name="aero/function/e-plus">
    <description>exp(M (alpha + alpha0)), Eq. 4.10</description>
    <exp><product><value>50.0</value><sum><property>aero/alpha-rad</property><value>0.47</value></sum></product></exp>
  </function>
  <function name="aero/function/sigma">
    <description>stall blending function sigma(alpha), Eq. 4.10</description>
    <quotient>
      <sum><value>1</value><property>aero/function/e-minus</property><property>aero/function/e-plus</property></sum>
      <product><sum><value>1</value><property>aero/function/e-minus</property></sum><sum><value>1</value><property>aero/function/e-plus</property></sum></product>
    </quotient>
  </function>
  <function name="aero/function/CL-linear">
    <description>C_L0 + C_Lalpha alpha</description>
    <sum><value>0.23</value><product><value>5.61</value><property>aero/alpha-rad</property></product></sum>
  </function>
  <function name="aero/function/CL-alpha">
    <description>(1 - sigma)(C_L0 + C_Lalpha alpha) + sigma 2 sign(alpha) sin^2(alpha) cos(alpha), Eq. 4.9</description>
    <sum>
      <product><difference><value>1</value><property>aero/function/sigma</property></difference><property>aero/function/CL-linear</property></product>
      <product><property>aero/function/sigma</property><value>2</value><sin><property>aero/alpha-rad</property></sin><abs><sin><property>aero/alpha-rad</property></sin></abs><cos><property>aero/alpha-rad</property></cos></product>
    </sum>
  </function>
  <axis name="LIFT">
    <function name="aero/force-or-moment/lift">
      <description>C_L(alpha) + C_Lq q c/2V + C_Ldelta_e delta_e</description>
      <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><sum><property>aero/function/CL-alpha</property><product><value>7.95</value><product><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product></product><product><value>0.13</value><property>fcs/elevator-pos-rad</property></product></sum></product>
    </function>
  </axis>
  <axis name="DRAG">
    <function name="aero/force-or-moment/drag">
      <description>C_Dp + (C_L0 + C_Lalpha alpha)^2 / (pi e AR) + C_Ddelta_e |delta_e|, Eq. 4.11 (pi e AR = 43.103)</description>
      <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><sum><value>0.043</value><product><value>0.0232</value><pow><property>aero/function/CL-linear</property><value>2</value></pow></product><product><value>0.0135</value><abs><property>fcs/elevator-pos-rad</property></abs></product></sum></product>
    </function>
  </axis>
  <axis name="SIDE">
    <function name="aero/force-or-moment/side">
      <description>C_Ybeta beta + C_Ydelta_a delta_a + C_Ydelta_r delta_r (C_Yp = C_Yr = 0)</description>
      <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><sum><product><value>-0.98</value><property>aero/beta-rad</property></product><product><value>0.075</value><property>fcs/aileron-pos-rad</property></product><product><value>0.19</value><property>fcs/rudder-book-rad</property></product></sum></product>
    </function>
  </axis>
  <axis name="ROLL">
    <function name="aero/force-or-moment/roll">
      <description>b (C_lbeta beta + C_lp p b/2V + C_lr r b/2V + C_ldelta_a delta_a + C_ldelta_r delta_r)</description>
      <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><sum><product><value>-0.13</value><property>aero/beta-rad</property></product><product><value>-0.51</value><product><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property></product></product><product><value>0.25</value><product><property>aero/bi2vel</property><property>velocities/r-aero-rad_sec</property></product></product><product><value>0.17</value><property>fcs/aileron-pos-rad</property></product><product><value>0.0024</value><property>fcs/rudder-book-rad</property></product></sum></product>
    </function>
  </axis>
  <axis name="PITCH">
    <function name="aero/force-or-moment/pitch">
      <description>c (C_m0 + C_malpha alpha + C_mq q c/2V + C_mdelta_e delta_e)</description>
      <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><sum><value>0.0135</value><product><value>-2.74</value><property>aero/alpha-rad</property></product><product><value>-38.21</value><product><property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property></product></product><product><value>-0.99</value><property>fcs/elevator-pos-rad</property></product></sum></product>
    </function>
  </axis>
  <axis name="YAW">
    <function name="aero/force-or-moment/yaw">
      <description>b (C_nbeta beta + C_np p b/2V + C_nr r b/2V + C_ndelta_a delta_a + C_ndelta_r delta_r)</description>
      <product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><sum><product><value>0.073</value><property>aero/beta-rad</property></product><product><value>-0.069</value><product><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property></product></product><product><value>-0.095</value><product><property>aero/bi2vel</property><property>velocities/r-aero-rad_sec</property></product></product><product><value>-0.011</value><property>fcs/aileron-pos-rad</property></product><product><value>-0.069</value><property>fcs/rudder-book-rad</property></product></sum></product>
    </function>
  </axis>
 </aerodynamics>
</fdm_config>

<?xml version="1.0"?>
<!--
  jsbcub's reset of JSBSim's initial-condition object (jsbcub.sim.Simulator.reset), not an
  aircraft. Loading a version-2 initialization file clears the IC object's history (its
  wind, the remains of earlier velocity and attitude settings), which no ic/ property can:
  with it, a reused instance starts exactly as a new one. Origin, level, at rest: the
  Simulator then writes its own start point.
-->
<initialize name="jsbcub_reset" version="2.0">
  <position frame="ECEF">
    <latitude unit="RAD" type="geodetic"> 0.0 </latitude>
    <longitude unit="RAD"> 0.0 </longitude>
    <altitudeMSL unit="FT"> 0.0 </altitudeMSL>
  </position>
  <orientation unit="RAD" frame="LOCAL">
    <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw>
  </orientation>
  <velocity unit="FT/SEC" frame="BODY"> <x> 0.0 </x> <y> 0.0 </y> <z> 0.0 </z> </velocity>
  <attitude_rate unit="RAD/SEC" frame="BODY">
    <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw>
  </attitude_rate>
</initialize>

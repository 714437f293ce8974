<?xml version="1.0"?>
<!--
  Piper J3-Cub 1/4-scale UAV for jsbcub. GENERATED from coefficients.toml by
  `jsbcub build-aircraft`: edit the TOML, not this file. Provenance of every number in
  README.md beside this file. Mass and inertia: thesis Table 2.1.
-->
<fdm_config name="j3cub_geometry" version="2.0" release="BETA">
  <fileheader>
    <author>jsbcub developers</author>
    <description>Piper J3-Cub quarter-scale UAV, geometry twin (thesis Table 2.1 mass properties, vortex-lattice (AVL) derivatives plus component estimates)</description>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 1.02108 </wingarea>
    <wingspan unit="M"> 2.68 </wingspan>
    <chord unit="M"> 0.381 </chord>
    <htailarea unit="M2"> 0.19 </htailarea>
    <htailarm unit="M"> 1.0 </htailarm>
    <vtailarea unit="M2"> 0.076 </vtailarea>
    <vtailarm unit="M"> 1.05 </vtailarm>
    <location name="AERORP" unit="M"> <x> 0.46 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0.60 </x> <y> 0.0 </y> <z> 0.10 </z> </location>
    <location name="VRP" unit="M"> <x> 0.46 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
  </metrics>

  <mass_balance>
    <ixx unit="KG*M2"> 0.9036 </ixx>
    <iyy unit="KG*M2"> 0.8196 </iyy>
    <izz unit="KG*M2"> 1.4721 </izz>
    <ixz unit="KG*M2"> 0.0648 </ixz>
    <ixy unit="KG*M2"> 0.0 </ixy>
    <iyz unit="KG*M2"> 0.0 </iyz>
    <emptywt unit="KG"> 5.3795 </emptywt>
    <location name="CG" unit="M"> <x> 0.46 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
  </mass_balance>

  <!-- No landing gear (thesis sec. 2.2.1); JSBSim needs the section to exist. -->
  <ground_reactions/>

  <propulsion>
    <engine file="gas26cc">
      <feed> 0 </feed>
      <thruster file="prop16x10">
        <location unit="M">
          <x> 0.08 </x> <y> 0.0 </y> <z> -0.03 </z>
        </location>
        <orient unit="DEG"> <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0.0 </p_factor>
      </thruster>
    </engine>
    <tank type="FUEL">
      <location unit="M"> <x> 0.46 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
      <!-- capacity: twice the fuel plus 10 % of the mass, room for the Monte Carlo's mass
           draws (jsbcub.uncertainty sets the contents; the tank sits at the CG) -->
      <capacity unit="KG"> 0.7480 </capacity>
      <contents unit="KG"> 0.1 </contents>
    </tank>
  </propulsion>

  <system file="jsbcub_autopilot"/>
  <system file="j3cub_fcs"/>
  <system name="alphadot_history">
    <!-- alpha rate of the previous frame, for aero/alphadot-eff-rad_sec -->
    <channel name="alphadot">
      <pure_gain name="alphadot-prev">
        <input>aero/alphadot-rad_sec</input>
        <gain>1.0</gain>
        <output>aero/alphadot-prev-rad_sec</output>
      </pure_gain>
    </channel>
  </system>

  <aerodynamics>
    <!-- Scalar coefficients, SI/radians, rates non-dimensional (see coefficients.toml). -->
    <property value="0.369859">aero/param/CL0</property>
    <property value="4.6662">aero/param/CLalpha</property>
    <property value="1.3">aero/param/CLmax</property>
    <property value="0.2443">aero/param/alpha_stall</property>
    <property value="6.87428">aero/param/CLq</property>
    <property value="0.949072">aero/param/CLalphadot</property>
    <property value="0.498651">aero/param/CLde</property>
    <property value="0.0299855">aero/param/CD0</property>
    <property value="0.0539881">aero/param/CD_k</property>
    <property value="0.15">aero/param/CL_mindrag</property>
    <property value="0.03">aero/param/CDde</property>
    <property value="0.25">aero/param/CDbeta2</property>
    <property value="0.0042296">aero/param/Cm0</property>
    <property value="-1.13179">aero/param/Cmalpha</property>
    <property value="-9.30163">aero/param/Cmq</property>
    <property value="-2.27652">aero/param/Cmalphadot</property>
    <property value="-1.2648">aero/param/Cmde</property>
    <property value="-0.235239">aero/param/CYbeta</property>
    <property value="-0.0649867">aero/param/CYp</property>
    <property value="0.126397">aero/param/CYr</property>
    <property value="0.112513">aero/param/CYdr</property>
    <property value="-0.0581902">aero/param/Clbeta</property>
    <property value="-0.481189">aero/param/Clp</property>
    <property value="0.117562">aero/param/Clr</property>
    <property value="-0.294047">aero/param/Clda</property>
    <property value="0.00653149">aero/param/Cldr</property>
    <property value="0.0227197">aero/param/Cnbeta</property>
    <property value="-0.0201647">aero/param/Cnp</property>
    <property value="-0.0513706">aero/param/Cnr</property>
    <property value="0.0214891">aero/param/Cnda</property>
    <property value="-0.046371">aero/param/Cndr</property>

    <property value="0.0">atmosphere/ext/p-gust-rad_sec</property>
    <function name="aero/p-eff-rad_sec">
      <description>p relative to the air, incl. rotational gusts</description>
      <difference>
        <property>velocities/p-aero-rad_sec</property>
        <property>atmosphere/ext/p-gust-rad_sec</property>
      </difference>
    </function>
    <property value="0.0">atmosphere/ext/q-gust-rad_sec</property>
    <function name="aero/q-eff-rad_sec">
      <description>q relative to the air, incl. rotational gusts</description>
      <difference>
        <property>velocities/q-aero-rad_sec</property>
        <property>atmosphere/ext/q-gust-rad_sec</property>
      </difference>
    </function>
    <property value="0.0">atmosphere/ext/r-gust-rad_sec</property>
    <function name="aero/r-eff-rad_sec">
      <description>r relative to the air, incl. rotational gusts</description>
      <difference>
        <property>velocities/r-aero-rad_sec</property>
        <property>atmosphere/ext/r-gust-rad_sec</property>
      </difference>
    </function>
    <function name="aero/alphadot-eff-rad_sec">
      <description>alpha rate extrapolated to the current state</description>
      <difference>
        <product> <value>2.0</value> <property>aero/alphadot-rad_sec</property> </product>
        <property>aero/alphadot-prev-rad_sec</property>
      </difference>
    </function>

    <axis name="LIFT">
      <function name="aero/coefficient/CL_alpha">
        <description>Lift due to alpha, with stall and post-stall</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar lookup="row">aero/alpha-rad</independentVar>
            <tableData>
               -0.52360   -0.54600
               -0.34907   -0.64238
               -0.24435   -0.77031
               -0.20944   -0.60743
               -0.17453   -0.44455
               -0.13963   -0.28167
               -0.10472   -0.11878
               -0.06981    0.04410
               -0.03491    0.20698
                0.00000    0.36986
                0.03491    0.53274
                0.06981    0.69562
                0.10472    0.85850
                0.13963    1.02138
                0.17453    1.17436
                0.19199    1.22936
                0.20944    1.26863
                0.22689    1.29218
                0.24435    1.29979
                0.26180    1.21854
                0.27925    1.13729
                0.31416    0.97497
                0.34907    0.94897
                0.38397    0.92297
                0.43633    0.88400
                0.52360    0.88400
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/coefficient/CL_q">
        <description>Lift due to pitch rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/ci2vel</property>
          <property>aero/q-eff-rad_sec</property>
          <property>aero/param/CLq</property>
        </product>
      </function>
      <function name="aero/coefficient/CL_alphadot">
        <description>Lift due to alpha rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/ci2vel</property>
          <property>aero/alphadot-eff-rad_sec</property>
          <property>aero/param/CLalphadot</property>
        </product>
      </function>
      <function name="aero/coefficient/CL_de">
        <description>Lift due to elevator</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/elevator-pos-rad</property>
          <property>aero/param/CLde</property>
        </product>
      </function>
    </axis>
    <axis name="DRAG">
      <function name="aero/coefficient/CD_0">
        <description>Zero-lift drag</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/param/CD0</property>
        </product>
      </function>
      <function name="aero/coefficient/CD_alpha">
        <description>Lift-dependent drag over alpha (polar on the lift table, stall)</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <table>
            <independentVar lookup="row">aero/alpha-rad</independentVar>
            <tableData>
               -0.52360    0.32924
               -0.34907    0.14092
               -0.24435    0.06813
               -0.20944    0.03097
               -0.17453    0.01908
               -0.13963    0.01006
               -0.10472    0.00390
               -0.06981    0.00061
               -0.03491    0.00018
                0.00000    0.00261
                0.03491    0.00791
                0.06981    0.01607
                0.10472    0.02710
                0.13963    0.04099
                0.17453    0.05665
                0.19199    0.06290
                0.20944    0.06756
                0.22689    0.07043
                0.24435    0.07140
                0.26180    0.07251
                0.27925    0.07506
                0.31416    0.08451
                0.34907    0.11045
                0.38397    0.13932
                0.43633    0.18802
                0.52360    0.28787
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/coefficient/CD_de">
        <description>Drag due to elevator</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <abs><property>fcs/elevator-pos-rad</property></abs>
          <property>aero/param/CDde</property>
        </product>
      </function>
      <function name="aero/coefficient/CD_beta">
        <description>Drag due to sideslip</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/beta-rad</property>
          <property>aero/beta-rad</property>
          <property>aero/param/CDbeta2</property>
        </product>
      </function>
    </axis>
    <axis name="SIDE">
      <function name="aero/coefficient/CY_beta">
        <description>Side force due to sideslip</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/beta-rad</property>
          <property>aero/param/CYbeta</property>
        </product>
      </function>
      <function name="aero/coefficient/CY_p">
        <description>Side force due to roll rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/bi2vel</property>
          <property>aero/p-eff-rad_sec</property>
          <property>aero/param/CYp</property>
        </product>
      </function>
      <function name="aero/coefficient/CY_r">
        <description>Side force due to yaw rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>aero/bi2vel</property>
          <property>aero/r-eff-rad_sec</property>
          <property>aero/param/CYr</property>
        </product>
      </function>
      <function name="aero/coefficient/CY_dr">
        <description>Side force due to rudder</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>fcs/rudder-pos-rad</property>
          <property>aero/param/CYdr</property>
        </product>
      </function>
    </axis>
    <axis name="ROLL">
      <function name="aero/coefficient/Cl_beta">
        <description>Roll due to sideslip</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/beta-rad</property>
          <property>aero/param/Clbeta</property>
        </product>
      </function>
      <function name="aero/coefficient/Cl_p">
        <description>Roll damping</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property>
          <property>aero/p-eff-rad_sec</property>
          <property>aero/param/Clp</property>
        </product>
      </function>
      <function name="aero/coefficient/Cl_r">
        <description>Roll due to yaw rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property>
          <property>aero/r-eff-rad_sec</property>
          <property>aero/param/Clr</property>
        </product>
      </function>
      <function name="aero/coefficient/Cl_da">
        <description>Roll due to aileron</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/aileron-pos-rad</property>
          <property>aero/param/Clda</property>
        </product>
      </function>
      <function name="aero/coefficient/Cl_dr">
        <description>Roll due to rudder</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/rudder-pos-rad</property>
          <property>aero/param/Cldr</property>
        </product>
      </function>
    </axis>
    <axis name="PITCH">
      <function name="aero/coefficient/Cm_0">
        <description>Pitching moment at zero alpha</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <property>aero/param/Cm0</property>
        </product>
      </function>
      <function name="aero/coefficient/Cm_alpha">
        <description>Pitch stiffness</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <property>aero/alpha-rad</property>
          <property>aero/param/Cmalpha</property>
        </product>
      </function>
      <function name="aero/coefficient/Cm_stall">
        <description>Nose-down pitch break past the stall</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <table>
            <independentVar lookup="row">aero/alpha-rad</independentVar>
            <tableData>
               -0.52360   -0.00000
               -0.34907   -0.00000
               -0.24435   -0.00000
               -0.20944   -0.00000
               -0.17453   -0.00000
               -0.13963   -0.00000
               -0.10472   -0.00000
               -0.06981   -0.00000
               -0.03491   -0.00000
                0.00000   -0.00000
                0.03491   -0.00000
                0.06981   -0.00000
                0.10472   -0.00000
                0.13963   -0.00000
                0.17453   -0.00000
                0.19199   -0.00000
                0.20944   -0.00000
                0.22689   -0.00000
                0.24435   -0.00002
                0.26180   -0.00875
                0.27925   -0.01748
                0.31416   -0.03493
                0.34907   -0.05238
                0.38397   -0.06984
                0.43633   -0.09602
                0.52360   -0.13965
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/coefficient/Cm_q">
        <description>Pitch damping</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <property>aero/ci2vel</property>
          <property>aero/q-eff-rad_sec</property>
          <property>aero/param/Cmq</property>
        </product>
      </function>
      <function name="aero/coefficient/Cm_alphadot">
        <description>Pitch due to alpha rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <property>aero/ci2vel</property>
          <property>aero/alphadot-eff-rad_sec</property>
          <property>aero/param/Cmalphadot</property>
        </product>
      </function>
      <function name="aero/coefficient/Cm_de">
        <description>Pitch due to elevator</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/cbarw-ft</property>
          <property>fcs/elevator-pos-rad</property>
          <property>aero/param/Cmde</property>
        </product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/coefficient/Cn_beta">
        <description>Weathercock stability</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/beta-rad</property>
          <property>aero/param/Cnbeta</property>
        </product>
      </function>
      <function name="aero/coefficient/Cn_p">
        <description>Yaw due to roll rate</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property>
          <property>aero/p-eff-rad_sec</property>
          <property>aero/param/Cnp</property>
        </product>
      </function>
      <function name="aero/coefficient/Cn_r">
        <description>Yaw damping</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>aero/bi2vel</property>
          <property>aero/r-eff-rad_sec</property>
          <property>aero/param/Cnr</property>
        </product>
      </function>
      <function name="aero/coefficient/Cn_da">
        <description>Adverse yaw due to aileron</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/aileron-pos-rad</property>
          <property>aero/param/Cnda</property>
        </product>
      </function>
      <function name="aero/coefficient/Cn_dr">
        <description>Yaw due to rudder</description>
        <product>
          <property>aero/qbar-psf</property>
          <property>metrics/Sw-sqft</property>
          <property>metrics/bw-ft</property>
          <property>fcs/rudder-pos-rad</property>
          <property>aero/param/Cndr</property>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>

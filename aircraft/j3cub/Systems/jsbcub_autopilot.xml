<?xml version="1.0"?>
<!--
  jsbcub's native autopilot (src/jsbcub/native.py renders this file; do not edit):
  the GA pitch objective's PID and support loops as JSBSim components. The pitch
  channel runs while ap/pitch-internal is 1, the support loops while ap/enabled is 1
  (a support PID's derivative while ap/<loop>-derivative is 1: its kd is not zero;
  jsbcub.native switches them all off after a flight). The Python loops are the
  reference (tests/test_native.py).
-->
<system name="jsbcub_autopilot">
  <property value="0.0">ap/enabled</property>
  <property value="0.0">ap/pitch-internal</property>
  <property value="0.0">ap/dt</property>
  <property value="0.0">ap/m-theta</property>
  <property value="0.0">ap/m-phi</property>
  <property value="0.0">ap/m-p</property>
  <property value="0.0">ap/m-r</property>
  <property value="0.0">ap/m-airspeed</property>
  <property value="0.0">ap/roll-kin</property>
  <property value="0.0">ap/roll-lim</property>
  <property value="0.0">ap/yaw-a</property>
  <property value="0.0">ap/yaw-b</property>
  <property value="0.0">ap/yaw-c</property>
  <property value="0.0">ap/yaw-d</property>
  <property value="0.0">ap/yaw-lo</property>
  <property value="0.0">ap/yaw-hi</property>
  <property value="0.0">ap/yaw-s</property>
  <property value="0.0">ap/roll-derivative</property>
  <property value="0.0">ap/speed-derivative</property>
  <property value="0.0">ap/pitch-kp</property>
  <property value="0.0">ap/pitch-ki</property>
  <property value="0.0">ap/pitch-kd</property>
  <property value="0.0">ap/pitch-b</property>
  <property value="0.0">ap/pitch-n</property>
  <property value="0.0">ap/pitch-lo</property>
  <property value="0.0">ap/pitch-hi</property>
  <property value="0.0">ap/pitch-tt</property>
  <property value="0.0">ap/pitch-ref</property>
  <property value="0.0">ap/pitch-d</property>
  <property value="0.0">ap/pitch-prev</property>
  <property value="0.0">ap/pitch-i</property>
  <property value="0.0">ap/roll-kp</property>
  <property value="0.0">ap/roll-ki</property>
  <property value="0.0">ap/roll-kd</property>
  <property value="0.0">ap/roll-b</property>
  <property value="0.0">ap/roll-n</property>
  <property value="0.0">ap/roll-lo</property>
  <property value="0.0">ap/roll-hi</property>
  <property value="0.0">ap/roll-tt</property>
  <property value="0.0">ap/roll-ref</property>
  <property value="0.0">ap/roll-d</property>
  <property value="0.0">ap/roll-prev</property>
  <property value="0.0">ap/roll-i</property>
  <property value="0.0">ap/speed-kp</property>
  <property value="0.0">ap/speed-ki</property>
  <property value="0.0">ap/speed-kd</property>
  <property value="0.0">ap/speed-b</property>
  <property value="0.0">ap/speed-n</property>
  <property value="0.0">ap/speed-lo</property>
  <property value="0.0">ap/speed-hi</property>
  <property value="0.0">ap/speed-tt</property>
  <property value="0.0">ap/speed-ref</property>
  <property value="0.0">ap/speed-d</property>
  <property value="0.0">ap/speed-prev</property>
  <property value="0.0">ap/speed-i</property>
  <channel name="pitch" execute="ap/pitch-internal">
    <fcs_function name="ap/pitch-e">
      <function><difference><property>ap/pitch-ref</property><property>ap/m-theta</property></difference></function>
    </fcs_function>
    <fcs_function name="ap/pitch-d">
      <function><quotient><sum><property>ap/pitch-d</property><product><property>ap/pitch-n</property><difference><product><value>-1.0</value><property>ap/m-theta</property></product><property>ap/pitch-prev</property></difference></product></sum><sum><value>1.0</value><product><property>ap/pitch-n</property><property>ap/dt</property></product></sum></quotient></function>
    </fcs_function>
    <fcs_function name="ap/pitch-prev">
      <function><product><value>-1.0</value><property>ap/m-theta</property></product></function>
    </fcs_function>
    <fcs_function name="ap/pitch-v">
      <function><sum><product><property>ap/pitch-kp</property><difference><product><property>ap/pitch-b</property><property>ap/pitch-ref</property></product><property>ap/m-theta</property></difference></product><product><property>ap/pitch-ki</property><property>ap/pitch-i</property></product><product><property>ap/pitch-kd</property><property>ap/pitch-d</property></product></sum></function>
    </fcs_function>
    <fcs_function name="ap/pitch-u">
      <function><ifthen><lt><property>ap/pitch-v</property><property>ap/pitch-lo</property></lt><property>ap/pitch-lo</property><ifthen><gt><property>ap/pitch-v</property><property>ap/pitch-hi</property></gt><property>ap/pitch-hi</property><property>ap/pitch-v</property></ifthen></ifthen></function>
      <output>fcs/elevator-cmd-rad</output>
    </fcs_function>
    <fcs_function name="ap/pitch-i">
      <function><ifthen><nq><property>ap/pitch-ki</property><value>0.0</value></nq><sum><property>ap/pitch-i</property><product><property>ap/dt</property><sum><property>ap/pitch-e</property><quotient><difference><property>ap/pitch-u</property><property>ap/pitch-v</property></difference><product><property>ap/pitch-ki</property><property>ap/pitch-tt</property></product></quotient></sum></product></sum><property>ap/pitch-i</property></ifthen></function>
    </fcs_function>
  </channel>
  <channel name="support" execute="ap/enabled">
    <fcs_function name="ap/roll-e">
      <function><difference><property>ap/roll-ref</property><property>ap/m-phi</property></difference></function>
    </fcs_function>
  </channel>
  <channel name="support-roll-derivative" execute="ap/roll-derivative">
    <fcs_function name="ap/roll-d">
      <function><quotient><sum><property>ap/roll-d</property><product><property>ap/roll-n</property><difference><property>ap/roll-e</property><property>ap/roll-prev</property></difference></product></sum><sum><value>1.0</value><product><property>ap/roll-n</property><property>ap/dt</property></product></sum></quotient></function>
    </fcs_function>
    <fcs_function name="ap/roll-prev">
      <function><property>ap/roll-e</property></function>
    </fcs_function>
  </channel>
  <channel name="support-roll" execute="ap/enabled">
    <fcs_function name="ap/roll-v">
      <function><sum><product><property>ap/roll-kp</property><difference><product><property>ap/roll-b</property><property>ap/roll-ref</property></product><property>ap/m-phi</property></difference></product><product><property>ap/roll-ki</property><property>ap/roll-i</property></product><product><property>ap/roll-kd</property><property>ap/roll-d</property></product></sum></function>
    </fcs_function>
    <fcs_function name="ap/roll-u">
      <function><ifthen><lt><property>ap/roll-v</property><property>ap/roll-lo</property></lt><property>ap/roll-lo</property><ifthen><gt><property>ap/roll-v</property><property>ap/roll-hi</property></gt><property>ap/roll-hi</property><property>ap/roll-v</property></ifthen></ifthen></function>
    </fcs_function>
    <fcs_function name="ap/roll-i">
      <function><ifthen><nq><property>ap/roll-ki</property><value>0.0</value></nq><sum><property>ap/roll-i</property><product><property>ap/dt</property><sum><property>ap/roll-e</property><quotient><difference><property>ap/roll-u</property><property>ap/roll-v</property></difference><product><property>ap/roll-ki</property><property>ap/roll-tt</property></product></quotient></sum></product></sum><property>ap/roll-i</property></ifthen></function>
    </fcs_function>
    <fcs_function name="ap/m-airspeed">
      <function><product><property>velocities/vt-fps</property><value>0.3048</value></product></function>
    </fcs_function>
    <fcs_function name="ap/speed-e">
      <function><difference><property>ap/speed-ref</property><property>ap/m-airspeed</property></difference></function>
    </fcs_function>
  </channel>
  <channel name="support-speed-derivative" execute="ap/speed-derivative">
    <fcs_function name="ap/speed-d">
      <function><quotient><sum><property>ap/speed-d</property><product><property>ap/speed-n</property><difference><property>ap/speed-e</property><property>ap/speed-prev</property></difference></product></sum><sum><value>1.0</value><product><property>ap/speed-n</property><property>ap/dt</property></product></sum></quotient></function>
    </fcs_function>
    <fcs_function name="ap/speed-prev">
      <function><property>ap/speed-e</property></function>
    </fcs_function>
  </channel>
  <channel name="support-commands" execute="ap/enabled">
    <fcs_function name="ap/speed-v">
      <function><sum><product><property>ap/speed-kp</property><difference><product><property>ap/speed-b</property><property>ap/speed-ref</property></product><property>ap/m-airspeed</property></difference></product><product><property>ap/speed-ki</property><property>ap/speed-i</property></product><product><property>ap/speed-kd</property><property>ap/speed-d</property></product></sum></function>
    </fcs_function>
    <fcs_function name="ap/speed-u">
      <function><ifthen><lt><property>ap/speed-v</property><property>ap/speed-lo</property></lt><property>ap/speed-lo</property><ifthen><gt><property>ap/speed-v</property><property>ap/speed-hi</property></gt><property>ap/speed-hi</property><property>ap/speed-v</property></ifthen></ifthen></function>
      <output>fcs/throttle-cmd-norm</output>
    </fcs_function>
    <fcs_function name="ap/speed-i">
      <function><ifthen><nq><property>ap/speed-ki</property><value>0.0</value></nq><sum><property>ap/speed-i</property><product><property>ap/dt</property><sum><property>ap/speed-e</property><quotient><difference><property>ap/speed-u</property><property>ap/speed-v</property></difference><product><property>ap/speed-ki</property><property>ap/speed-tt</property></product></quotient></sum></product></sum><property>ap/speed-i</property></ifthen></function>
    </fcs_function>
    <fcs_function name="ap/aileron-v">
      <function><product><property>ap/roll-kin</property><difference><property>ap/roll-u</property><property>ap/m-p</property></difference></product></function>
    </fcs_function>
    <fcs_function name="ap/aileron">
      <function><ifthen><lt><property>ap/aileron-v</property><product><value>-1.0</value><property>ap/roll-lim</property></product></lt><product><value>-1.0</value><property>ap/roll-lim</property></product><ifthen><gt><property>ap/aileron-v</property><property>ap/roll-lim</property></gt><property>ap/roll-lim</property><property>ap/aileron-v</property></ifthen></ifthen></function>
      <output>fcs/aileron-cmd-rad</output>
    </fcs_function>
    <fcs_function name="ap/yaw-v">
      <function><sum><product><property>ap/yaw-c</property><property>ap/yaw-s</property></product><product><property>ap/yaw-d</property><property>ap/m-r</property></product></sum></function>
    </fcs_function>
    <fcs_function name="ap/yaw-y">
      <function><ifthen><lt><property>ap/yaw-v</property><property>ap/yaw-lo</property></lt><property>ap/yaw-lo</property><ifthen><gt><property>ap/yaw-v</property><property>ap/yaw-hi</property></gt><property>ap/yaw-hi</property><property>ap/yaw-v</property></ifthen></ifthen></function>
      <output>fcs/rudder-cmd-rad</output>
    </fcs_function>
    <fcs_function name="ap/yaw-s">
      <function><sum><product><property>ap/yaw-a</property><property>ap/yaw-s</property></product><product><property>ap/yaw-b</property><property>ap/m-r</property></product></sum></function>
    </fcs_function>
    <fcs_function name="ap/m-theta">
      <function><property>attitude/theta-rad</property></function>
    </fcs_function>
    <fcs_function name="ap/m-phi">
      <function><property>attitude/phi-rad</property></function>
    </fcs_function>
    <fcs_function name="ap/m-p">
      <function><property>velocities/p-rad_sec</property></function>
    </fcs_function>
    <fcs_function name="ap/m-r">
      <function><property>velocities/r-rad_sec</property></function>
    </fcs_function>
  </channel>
</system>

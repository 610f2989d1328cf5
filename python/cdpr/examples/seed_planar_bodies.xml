<?xml version="1.0" encoding="utf-8"?>
<bodies_system>
    <links>
      <link_rigid num="1" name="seed planar">
        <joint type="P_XY" q_initial="0 0.3" q_min="-10 -10" q_max="10 10"/>
        <physical>
          <mass>0.112</mass>
          <com_location>0 0 0</com_location>
          <end_location>0.0 0.0 0.0</end_location>
          <inertia ref="com">
            <Ixx>0.0</Ixx>
            <Iyy>0.0</Iyy>
            <Izz>9.333333333333334e-05</Izz>
            <Ixy>0</Ixy>
            <Ixz>0</Ixz>
            <Iyz>0</Iyz>
          </inertia>
        </physical>
        <parent>
          <num>0</num>
          <location>0 0 0</location>
        </parent>
      </link_rigid>
    </links>
</bodies_system>

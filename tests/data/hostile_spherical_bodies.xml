<?xml version="1.0" encoding="utf-8"?>
<bodies_system>
    <links>
      <link_rigid num="1" name="spherical">
        <joint type="S_EULER_XYZ" q_initial="0.1 0.2 0.3" q_min="-10 -10 -10" q_max="10 10 10"/>
        <physical>
          <mass>1.5</mass>
          <com_location>0 0 0</com_location>
          <end_location>0.0 0.0 0.0</end_location>
          <inertia ref="com">
            <Ixx>0.03</Ixx>
            <Iyy>0.02</Iyy>
            <Izz>0.01</Izz>
            <Ixy>0</Ixy>
            <Ixz>0</Ixz>
            <Iyz>0</Iyz>
          </inertia>
        </physical>
        <parent>
          <num>0</num>
          <location>0 0.5 0.25</location>
        </parent>
      </link_rigid>
    </links>
</bodies_system>

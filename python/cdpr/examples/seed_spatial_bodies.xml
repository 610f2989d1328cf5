<?xml version="1.0" encoding="utf-8"?>
<bodies_system>
    <links>
      <link_rigid num="1" name="seed spatial">
        <joint type="SPATIAL_EULER_XYZ" q_initial="0 0 0.3 0 0 0" q_min="-10 -10 -10 -10 -10 -10" q_max="10 10 10 10 10 10"/>
        <physical>
          <mass>0.248</mass>
          <com_location>0 0 0</com_location>
          <end_location>0.0 0.0 0.0</end_location>
          <inertia ref="com">
            <Ixx>0.00011624999999999999</Ixx>
            <Iyy>0.00024179999999999997</Iyy>
            <Izz>0.00020924999999999996</Izz>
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

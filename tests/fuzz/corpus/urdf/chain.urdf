<?xml version="1.0"?>
<robot name="chain">
<link name="base"><inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="3"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<link name="a"><inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<link name="b"><inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<link name="c"><inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0.1 -0.2" rpy="0 0 1.57"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="3"/></joint>
<joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0.1 -0.2" rpy="0 0 1.57"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="3"/></joint>
<joint name="j3" type="continuous"><parent link="b"/><child link="c"/><origin xyz="0 0.1 -0.2" rpy="0 0 1.57"/><axis xyz="1 0 0"/></joint>
</robot>

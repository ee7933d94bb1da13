<robot name="tree">
<!-- a comment -->
<link name="root"/>
<link name="left"><inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<link name="right"><inertial><origin xyz="0 0 -0.1" rpy="0.1 0.2 0.3"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
<link name="frame"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
<joint name="l" type="revolute"><parent link="root"/><child link="left"/><origin xyz="0 0.1 -0.2" rpy="0 0 1.57"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="3"/></joint>
<joint name="r" type="revolute"><parent link="root"/><child link="right"/><origin xyz="0 0.1 -0.2" rpy="0 0 1.57"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="3"/></joint>
<joint name="f" type="fixed"><parent link="left"/><child link="frame"/><origin xyz="0 0.1 -0.2" rpy="0 0 1.57"/></joint>
<transmission name="t"><joint name="l"/></transmission>
</robot>

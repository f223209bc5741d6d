<?xml version="1.0"?>
<package format="3">
  <name>st_test_description</name>
  <version>0.0.1</version>
  <description>A vendor-style arm description for the supertwist tests: a URDF six folders deep,
    meshes, and a xacro with arguments, $(find ...) and a relative include.</description>
  <maintainer email="dev@example.com">supertwist</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
</package>

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>guidance_node</name>
  <version>0.1.0</version>
  <description>Guidance node of the REMUS-100 spiral dive: depth and yaw references with feed-forward rates, in step with the simulator's ticks.</description>
  <maintainer email="maintainers@remus-spiral-autopilot.example.org">remus-spiral-autopilot maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>auv_contract</exec_depend>
  <exec_depend>rclpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
